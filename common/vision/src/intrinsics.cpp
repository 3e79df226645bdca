#include "evfuse/vision/intrinsics.hpp"

#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>

#include <yaml-cpp/yaml.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "evfuse/config/document.hpp"

namespace evfuse::vision {

namespace {

constexpr const char* kFormat = "evfuse.intrinsics.v1";

bool valid_distortion_count(std::size_t n) {
  return n == 4 || n == 5 || n == 8 || n == 12 || n == 14;
}

}  // namespace

namespace {
bool find_board(const cv::Mat& gray, cv::Size board, int flags, std::vector<cv::Point2f>& corners) {
  try {
    return cv::findChessboardCorners(gray, board, corners, flags);
  } catch (const cv::Exception&) {
    return false;
  }
}
}  // namespace

Result<IntrinsicsResult> calibrate_chessboard(
    const std::vector<std::string>& image_paths, cv::Size board_inner_corners, double square_mm,
    const std::function<void(std::size_t, std::size_t, const std::string&, bool)>& progress) {
  const auto side_ok = [](int n) { return n >= 3 && n <= kMaxBoardCorners; };
  if (!side_ok(board_inner_corners.width) || !side_ok(board_inner_corners.height)) {
    return Error{"calibrate_chessboard: the board needs 3 to " + std::to_string(kMaxBoardCorners) +
                 " inner corners per side, got " + std::to_string(board_inner_corners.width) + "x" +
                 std::to_string(board_inner_corners.height)};
  }
  if (!(square_mm > 0) || !std::isfinite(square_mm)) {
    return Error{"calibrate_chessboard: square_mm must be > 0"};
  }
  IntrinsicsResult r;
  r.board_inner_corners = board_inner_corners;
  r.square_mm = square_mm;

  std::vector<cv::Point3f> board;
  for (int y = 0; y < board_inner_corners.height; ++y) {
    for (int x = 0; x < board_inner_corners.width; ++x) {
      board.emplace_back(static_cast<float>(x * square_mm), static_cast<float>(y * square_mm),
                         0.0F);
    }
  }
  std::vector<std::vector<cv::Point3f>> object_points;
  std::vector<std::vector<cv::Point2f>> image_points;
  auto reject = [&r](const std::string& path, const std::string& why) {
    r.rejected_images.push_back(path);
    r.rejection_reasons.push_back(why);
  };
  const int flags = cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE;
  for (const std::string& path : image_paths) {
    const cv::Mat gray = cv::imread(path, cv::IMREAD_GRAYSCALE);
    if (gray.empty()) {
      reject(path, "cannot be read as an image");
      continue;
    }
    // The calibration size is that of the first image with a board, so a stray image (another
    // size, no board) matched by a glob does not reject all the others.
    if (r.image_size.area() != 0 && gray.size() != r.image_size) {
      reject(path, "size differs from the first image with a board");
      continue;
    }
    std::vector<cv::Point2f> corners;
    const bool found = find_board(gray, board_inner_corners, flags, corners);
    if (progress)
      progress(r.used_images.size() + r.rejected_images.size() + 1, image_paths.size(), path,
               found);
    if (!found) {
      reject(path, "no complete chessboard found");
      continue;
    }
    if (r.image_size.area() == 0) r.image_size = gray.size();
    cv::cornerSubPix(gray, corners, cv::Size(11, 11), cv::Size(-1, -1),
                     cv::TermCriteria(cv::TermCriteria::EPS | cv::TermCriteria::COUNT, 30, 0.001));
    r.used_images.push_back(path);
    object_points.push_back(board);
    image_points.push_back(std::move(corners));
  }
  if (image_points.size() < 3) {
    return Error{"calibrate_chessboard: a board was found in only " +
                 std::to_string(image_points.size()) + " of " + std::to_string(image_paths.size()) +
                 " images (need at least 3)"};
  }

  cv::Mat k;
  cv::Mat dist;
  std::vector<cv::Mat> rvecs;
  std::vector<cv::Mat> tvecs;
  try {
    r.rms_px =
        cv::calibrateCamera(object_points, image_points, r.image_size, k, dist, rvecs, tvecs, 0);
  } catch (const cv::Exception& e) {
    return Error{std::string("calibrate_chessboard: calibrateCamera failed: ") + e.what()};
  }
  r.camera_matrix = cv::Matx33d(k.ptr<double>());
  dist.reshape(1, 1).copyTo(r.distortion);

  for (std::size_t i = 0; i < image_points.size(); ++i) {
    std::vector<cv::Point2f> projected;
    cv::projectPoints(object_points[i], rvecs[i], tvecs[i], k, dist, projected);
    double sum = 0;
    for (std::size_t j = 0; j < projected.size(); ++j) {
      const cv::Point2f d = projected[j] - image_points[i][j];
      sum += static_cast<double>(d.dot(d));
    }
    r.per_image_rms_px.push_back(std::sqrt(sum / static_cast<double>(projected.size())));
  }
  return r;
}

Status write_intrinsics_yaml(const std::string& path, const IntrinsicsResult& r) {
  YAML::Emitter out;
  out.SetDoublePrecision(std::numeric_limits<double>::max_digits10);
  out << YAML::Comment("evfuse camera intrinsics: pinhole + OpenCV distortion model")
      << YAML::Newline;
  out << YAML::BeginMap;
  out << YAML::Key << "format" << YAML::Value << kFormat;
  out << YAML::Key << "image_width" << YAML::Value << r.image_size.width;
  out << YAML::Key << "image_height" << YAML::Value << r.image_size.height;
  out << YAML::Key << "camera_matrix" << YAML::Comment("3x3, row-major, pixels") << YAML::Value
      << YAML::Flow << YAML::BeginSeq;
  for (int i = 0; i < 9; ++i) out << r.camera_matrix.val[i];
  out << YAML::EndSeq;
  out << YAML::Key << "distortion" << YAML::Comment("OpenCV order: k1 k2 p1 p2 k3 ...")
      << YAML::Value << YAML::Flow << r.distortion;
  out << YAML::Key << "rms_px" << YAML::Value << r.rms_px;
  out << YAML::Key << "calibration" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "board_inner_corners" << YAML::Value << YAML::Flow << YAML::BeginSeq
      << r.board_inner_corners.width << r.board_inner_corners.height << YAML::EndSeq;
  out << YAML::Key << "square_mm" << YAML::Value << r.square_mm;
  out << YAML::Key << "used_images" << YAML::Value << r.used_images;
  out << YAML::Key << "per_image_rms_px" << YAML::Value << YAML::Flow << r.per_image_rms_px;
  out << YAML::Key << "rejected_images" << YAML::Value << r.rejected_images;
  out << YAML::Key << "rejection_reasons" << YAML::Value << r.rejection_reasons;
  out << YAML::EndMap;
  out << YAML::EndMap;
  if (!out.good()) return Error{"write_intrinsics_yaml: " + out.GetLastError()};
  std::ofstream f(path);
  f << out.c_str() << '\n';
  f.close();
  if (!f) return Error{"write_intrinsics_yaml: cannot write " + path};
  return {};
}

Result<IntrinsicsResult> read_intrinsics_yaml(const std::string& path) {
  Result<config::Document> doc = config::Document::open(path);
  if (!doc.ok()) return doc.error();
  IntrinsicsResult r;
  try {
    const config::Node root = doc->root();
    const std::string format = root.get<std::string>("format");
    if (format != kFormat) root.fail("format", "expected '" + std::string(kFormat) + "'");
    r.image_size.width = root.get<int>("image_width");
    r.image_size.height = root.get<int>("image_height");
    if (r.image_size.width <= 0) root.fail("image_width", "expected a width > 0");
    if (r.image_size.height <= 0) root.fail("image_height", "expected a height > 0");
    const std::vector<double> k = root.get_list<double>("camera_matrix");
    if (k.size() != 9) root.fail("camera_matrix", "expected 9 numbers (3x3, row-major)");
    for (int i = 0; i < 9; ++i) r.camera_matrix.val[i] = k[static_cast<std::size_t>(i)];
    r.distortion = root.get_list<double>("distortion");
    if (!valid_distortion_count(r.distortion.size())) {
      root.fail("distortion", "expected 4, 5, 8, 12 or 14 coefficients");
    }
    r.rms_px = root.get<double>("rms_px");
    if (root.has("calibration")) {
      const config::Node c = root.section("calibration");
      const std::vector<int> board = c.get_list<int>("board_inner_corners");
      if (board.size() != 2) c.fail("board_inner_corners", "expected [columns, rows]");
      r.board_inner_corners = cv::Size(board[0], board[1]);
      r.square_mm = c.get<double>("square_mm");
      r.used_images = c.get_list<std::string>("used_images");
      r.per_image_rms_px = c.get_list<double>("per_image_rms_px");
      if (r.per_image_rms_px.size() != r.used_images.size()) {
        c.fail("per_image_rms_px", "expected one value per used image");
      }
      r.rejected_images = c.get_list<std::string>("rejected_images");
      r.rejection_reasons = c.get_list<std::string>("rejection_reasons");
      if (r.rejection_reasons.size() != r.rejected_images.size()) {
        c.fail("rejection_reasons", "expected one reason per rejected image");
      }
    }
    doc->check_unknown_keys();
  } catch (const config::ConfigError& e) {
    return Error{e.what()};
  }
  return r;
}

}  // namespace evfuse::vision
