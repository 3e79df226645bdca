#pragma once
/// @file
/// @brief RGB-camera intrinsics: chessboard calibration, a documented YAML file format, and an
/// Undistorter that builds its remap tables once.
///
/// YAML format (written by write_intrinsics_yaml(), read by read_intrinsics_yaml()):
/// @code
///   # evfuse camera intrinsics: pinhole + OpenCV distortion model
///   format: evfuse.intrinsics.v1
///   image_width: 1920                # pixels the calibration images had
///   image_height: 1200
///   camera_matrix: [fx, 0, cx, 0, fy, cy, 0, 0, 1]   # 3x3, row-major, pixels
///   distortion: [k1, k2, p1, p2, k3]                 # OpenCV order; 4, 5, 8, 12 or 14 numbers
///   rms_px: 0.21                     # RMS reprojection error of the calibration, pixels
///   calibration:                     # optional: how the numbers were obtained
///     board_inner_corners: [9, 6]    # columns, rows of inner corners
///     square_mm: 25.0
///     used_images: [a.png, ...]
///     per_image_rms_px: [0.2, ...]   # one per used image
///     rejected_images: [b.png, ...]  # board not found / unreadable
/// @endcode
/// Numbers are written with 17 significant digits, so a write/read round trip is exact. Unknown
/// keys are rejected when reading; errors name the file, line and key.

#include <functional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "evfuse/core/result.hpp"

namespace evfuse::vision {

/// @brief Calibrated intrinsics and how they were obtained.
struct IntrinsicsResult {
  cv::Matx33d camera_matrix = cv::Matx33d::eye();  ///< K, pixels.
  std::vector<double> distortion;                  ///< OpenCV order (k1, k2, p1, p2, k3, ...).
  cv::Size image_size;                             ///< Size of the calibration images.
  double rms_px = 0;                               ///< RMS reprojection error over all corners.
  cv::Size board_inner_corners;  ///< Chessboard inner corners (columns, rows); 0 if unknown.
  double square_mm = 0;          ///< Chessboard square side; 0 if unknown.
  std::vector<std::string> used_images;        ///< Images whose board was found, in input order.
  std::vector<double> per_image_rms_px;        ///< RMS reprojection error per used image.
  std::vector<std::string> rejected_images;    ///< Unreadable, wrong size, or no board found.
  std::vector<std::string> rejection_reasons;  ///< One per rejected image.

  friend bool operator==(const IntrinsicsResult&, const IntrinsicsResult&) = default;
};

/// @brief Most inner corners per side of a calibration board.
inline constexpr int kMaxBoardCorners = 64;

/// @brief Calibrates from chessboard images: findChessboardCorners (adaptive threshold +
/// normalise), cornerSubPix (11x11, 30 iterations / 0.001 px), calibrateCamera (5-parameter
/// distortion k1 k2 p1 p2 k3). Images that cannot be read, show no complete board, or differ
/// in size from the first image with a board are rejected and listed. Fails when fewer than 3
/// images remain or the arguments are invalid.
/// Boards need 3 to kMaxBoardCorners inner corners per side. `progress`, when set, is called after
/// each image with (images done, total, path, whether a board was found).
Result<IntrinsicsResult> calibrate_chessboard(
    const std::vector<std::string>& image_paths, cv::Size board_inner_corners, double square_mm,
    const std::function<void(std::size_t, std::size_t, const std::string&, bool)>& progress = {});

/// @brief Writes `result` in the format documented above.
Status write_intrinsics_yaml(const std::string& path, const IntrinsicsResult& result);

/// @brief Reads the format documented above (the calibration section is optional).
Result<IntrinsicsResult> read_intrinsics_yaml(const std::string& path);

/// @brief Output geometry of an Undistorter.
struct UndistortParams {
  double alpha = 0.0;  ///< cv::getOptimalNewCameraMatrix free scaling: 0 = only valid pixels,
                       ///< 1 = every source pixel kept; < 0 = keep the original K.
  cv::Size output_size{0, 0};  ///< 0 x 0 = the calibration image size.
  int interpolation = 1;       ///< cv::INTER_LINEAR (1), cv::INTER_NEAREST (0), ...
};

/// @brief Undistorts frames of one camera: the cv::initUndistortRectifyMap tables are built once
/// in the constructor, process() is a cv::remap.
class Undistorter {
 public:
  using Params = UndistortParams;

  /// @brief Builds the maps; throws std::invalid_argument when the intrinsics are unusable.
  explicit Undistorter(const IntrinsicsResult& intrinsics, const Params& params = Params{});

  /// @brief Undistorts one frame of the calibration size (any type remap supports).
  void process(const cv::Mat& in, cv::Mat& out) const;
  /// @brief Undistorted (output-image) position of a distorted input pixel.
  cv::Point2d undistort_point(cv::Point2d distorted) const;
  /// @brief The camera matrix of the output image (distortion-free).
  const cv::Matx33d& new_camera_matrix() const noexcept { return new_k_; }
  /// @brief Output image size.
  cv::Size output_size() const noexcept { return out_size_; }

 private:
  IntrinsicsResult in_;
  Params params_;
  cv::Matx33d new_k_;
  cv::Size out_size_;
  cv::Mat map1_;
  cv::Mat map2_;
};

}  // namespace evfuse::vision
