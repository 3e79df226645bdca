#pragma once
/// @file
/// @brief The event pixel -> RGB pixel transform (affine or homography) used by every library:
/// its model, the 3x3 matrix, application with the homogeneous division, the inverse and the
/// validity check. YAML reading and writing: evfuse/geometry/config.hpp.
///
/// Pixel convention (both images): the centre of pixel (i, j) is the coordinate (i, j).

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <opencv2/core.hpp>

#include "evfuse/core/result.hpp"

namespace evfuse::geometry {

/// @brief The family of the event -> RGB transform.
enum class TransformModel : std::uint8_t { kAffine, kHomography };

/// @brief "affine" or "homography"; nullopt for anything else.
std::optional<TransformModel> parse_transform_model(std::string_view text);
/// @brief The spelling parse_transform_model() accepts.
std::string_view to_string(TransformModel model);

/// @brief Applies the 3x3 matrix `m` to (p.x, p.y, 1), with the homogeneous division. Works for
/// any planar projective map (event -> RGB, world -> image, the normalisers of a fit).
cv::Point2d apply(const cv::Matx33d& m, cv::Point2d p);
/// @brief apply() to every point of `pts`.
std::vector<cv::Point2d> apply(const cv::Matx33d& m, const std::vector<cv::Point2d>& pts);

/// @brief Parses 9 numbers separated by commas, semicolons, brackets and/or blanks, row-major
/// (a command-line matrix). Errors: "'x' is not a number (...)", "expected 9 numbers (...)".
Result<cv::Matx33d> parse_matrix(const std::string& text);

/// @brief Checks that every entry of `m` is finite and that it is invertible (|det| >= 1e-12).
/// Errors: "every entry must be finite", "not invertible".
Status check_invertible(const cv::Matx33d& m);

/// @brief Checks an event -> RGB matrix: check_invertible(), an affine one has the last row
/// (0, 0, 1) (within 1e-12), and the projective denominator m(2,0) x + m(2,1) y + m(2,2) has the
/// sign of m(2,2) (is positive once the matrix is scaled to m(2,2) = 1) at the four corner pixel
/// centres of `event_size`, hence over the whole event image. The error message names the first
/// rule broken (without a key prefix).
Status check_transform(const cv::Matx33d& m, TransformModel model, cv::Size event_size);

/// @brief An event pixel -> RGB pixel transform: a model and a 3x3 matrix acting on (x, y, 1).
///
/// Construction does not check anything; call validate() with the event image size.
class EventToRgb {
 public:
  /// @brief The identity, as a homography.
  EventToRgb() = default;
  /// @brief `matrix` (event px -> RGB px) of the family `model`.
  EventToRgb(TransformModel model, const cv::Matx33d& matrix) : model_(model), matrix_(matrix) {}

  /// @brief The family.
  TransformModel model() const noexcept { return model_; }
  /// @brief The 3x3 matrix, event px -> RGB px.
  const cv::Matx33d& matrix() const noexcept { return matrix_; }

  /// @brief The RGB pixel of the event pixel `event_px` (with the homogeneous division).
  cv::Point2d apply(cv::Point2d event_px) const { return geometry::apply(matrix_, event_px); }
  /// @brief apply() to every point of `event_px`.
  std::vector<cv::Point2d> apply(const std::vector<cv::Point2d>& event_px) const {
    return geometry::apply(matrix_, event_px);
  }

  /// @brief The RGB px -> event px transform of the same model: matrix() * inverse().matrix()
  /// is the identity (an affine inverse is computed in closed form and keeps the last row
  /// (0, 0, 1) exactly). Only meaningful for an invertible matrix (see validate()).
  EventToRgb inverse() const;

  /// @brief check_transform(matrix(), model(), event_size).
  Status validate(cv::Size event_size) const {
    return check_transform(matrix_, model_, event_size);
  }

  /// @brief Same model and bit-identical matrix entries.
  friend bool operator==(const EventToRgb& a, const EventToRgb& b) {
    return a.model_ == b.model_ && a.matrix_ == b.matrix_;
  }

 private:
  TransformModel model_ = TransformModel::kHomography;
  cv::Matx33d matrix_ = cv::Matx33d::eye();
};

}  // namespace evfuse::geometry
