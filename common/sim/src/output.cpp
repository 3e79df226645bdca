#include "output.hpp"

#include <iomanip>
#include <sstream>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "evfuse/events/accumulator.hpp"
#include "evfuse/geometry/config.hpp"

namespace evfuse::sim::detail {

Status EventFileWriter::open(const std::filesystem::path& path, SensorSize sensor,
                             const std::vector<std::pair<std::string, std::string>>& header) {
  path_ = path;
  out_.open(path, std::ios::binary | std::ios::trunc);
  if (!out_) return Error{"cannot write " + path.string()};
  const std::string h = io::make_evt3_header(sensor, header);
  out_.write(h.data(), static_cast<std::streamsize>(h.size()));
  return {};
}

Status EventFileWriter::write(std::span<const Event> events) {
  encoder_.encode(events, {}, buffer_);
  if (buffer_.size() < (1u << 20)) return {};
  out_.write(reinterpret_cast<const char*>(buffer_.data()),
             static_cast<std::streamsize>(buffer_.size()));
  buffer_.clear();
  if (!out_) return Error{"write failed: " + path_.string()};
  return {};
}

Status EventFileWriter::close() {
  out_.write(reinterpret_cast<const char*>(buffer_.data()),
             static_cast<std::streamsize>(buffer_.size()));
  buffer_.clear();
  out_.close();
  if (!out_) return Error{"write failed: " + path_.string()};
  if (encoder_.stats().dropped != 0) {
    return Error{"EVT 3.0 encoder dropped " + std::to_string(encoder_.stats().dropped) +
                 " events (out of range): " + path_.string()};
  }
  return {};
}

Status write_timestamps(const std::filesystem::path& path,
                        const std::vector<std::pair<std::string, std::int64_t>>& rows) {
  std::ofstream out(path, std::ios::trunc);
  if (!out) return Error{"cannot write " + path.string()};
  out << "frame,t_us\n";
  for (const auto& [name, t] : rows) out << name << "," << t << "\n";
  if (!out) return Error{"write failed: " + path.string()};
  return {};
}

namespace {

cv::Mat polarity_bgr(std::span<const Event> events, cv::Size size) {
  cv::Mat grey;
  events::render_polarity(
      events, {static_cast<std::uint16_t>(size.width), static_cast<std::uint16_t>(size.height)},
      grey);
  cv::Mat bgr(size, CV_8UC3, cv::Scalar(40, 30, 25));
  bgr.setTo(cv::Scalar(255, 255, 255), grey == events::kPixelOn);
  bgr.setTo(cv::Scalar(230, 120, 20), grey == events::kPixelOff);
  return bgr;
}

}  // namespace

Status write_calibration(const std::filesystem::path& path, const CalibrationInfo& info) {
  std::ofstream out(path, std::ios::trunc);
  if (!out) return Error{"cannot write " + path.string()};
  out << "# Ground truth of an evfuse simulate recording (" << info.source << ").\n"
      << "# transform: event pixel (x, y, 1) -> RGB pixel, row-major 3x3; pixel centres at\n"
      << "# integer coordinates in both images. No lens distortion is simulated: both cameras\n"
      << "# are ideal projective cameras, so no intrinsics are needed to use the transform.\n"
      << "format: evfuse.calibration.v1\n"
      << "source: ground_truth\n"
      << "transform: " << geometry::matrix_flow_text(info.transform) << "\n"
      << "transform_model: " << geometry::to_string(info.model) << "\n"
      << "event_width: " << info.event_size.width << "\n"
      << "event_height: " << info.event_size.height << "\n"
      << "rgb_width: " << info.rgb_size.width << "\n"
      << "rgb_height: " << info.rgb_size.height << "\n"
      << "distortion: none\n";
  for (const auto& [key, m] : info.extra_matrices)
    out << key << ": " << geometry::matrix_flow_text(m) << "\n";
  for (const auto& [key, v] : info.extra_values) out << key << ": " << v << "\n";
  if (!out) return Error{"write failed: " + path.string()};
  return {};
}

Status write_gallery(const std::filesystem::path& dir, const std::string& prefix,
                     const cv::Mat& rgb, std::span<const Event> events, cv::Size event_size,
                     const Mat3& event_to_rgb, const std::vector<io::LabelBox>& boxes) {
  std::filesystem::create_directories(dir);
  const cv::Mat ev = polarity_bgr(events, event_size);
  cv::Mat overlay = rgb.clone();
  for (const Event& e : events) {
    const cv::Point2d p =
        geometry::apply(event_to_rgb, {static_cast<double>(e.x), static_cast<double>(e.y)});
    const cv::Point q(static_cast<int>(std::lround(p.x)), static_cast<int>(std::lround(p.y)));
    if (q.x < 0 || q.y < 0 || q.x >= overlay.cols || q.y >= overlay.rows) continue;
    overlay.at<cv::Vec3b>(q) =
        e.p == Polarity::kOn ? cv::Vec3b(255, 255, 255) : cv::Vec3b(255, 140, 0);
  }
  for (const auto& b : boxes) {
    cv::rectangle(
        overlay, cv::Rect2d(b.x_center - b.width / 2, b.y_center - b.height / 2, b.width, b.height),
        cv::Scalar(0, 220, 255), 1, cv::LINE_8);
  }
  const std::vector<int> png{cv::IMWRITE_PNG_COMPRESSION, 9};
  bool ok = cv::imwrite((dir / (prefix + "_rgb.png")).string(), rgb, png);
  ok = ok && cv::imwrite((dir / (prefix + "_events.png")).string(), ev, png);
  ok = ok && cv::imwrite((dir / (prefix + "_overlay.png")).string(), overlay, png);
  if (!ok) return Error{"cannot write the gallery images in " + dir.string()};
  return {};
}

Status prepare_output(const std::filesystem::path& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir / "rgb", ec);
  if (ec) return Error{"cannot create " + (dir / "rgb").string() + ": " + ec.message()};
  for (const auto& entry : std::filesystem::directory_iterator(dir / "rgb", ec)) {
    if (entry.path().extension() == ".png") std::filesystem::remove(entry.path(), ec);
  }
  std::filesystem::remove(dir / "rgb_shake.csv", ec);
  return {};
}

std::string frame_name(int index) {
  std::ostringstream s;
  s << std::setw(6) << std::setfill('0') << index << ".png";
  return s.str();
}

}  // namespace evfuse::sim::detail
