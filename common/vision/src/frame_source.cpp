#include "evfuse/vision/frame_source.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <set>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

namespace evfuse::vision {

namespace fs = std::filesystem;

namespace {

std::string trim(std::string s) {
  const auto first = s.find_first_not_of(" \t\r");
  const auto last = s.find_last_not_of(" \t\r");
  return first == std::string::npos ? std::string{} : s.substr(first, last - first + 1);
}

Error csv_error(const fs::path& csv, int line, const std::string& what) {
  return Error{csv.string() + ":" + std::to_string(line) + ": " + what};
}

Microseconds frame_time(std::uint64_t index, double fps) {
  return Microseconds(std::llround(static_cast<double>(index) * 1e6 / fps));
}

class ImageFolderSource final : public FrameSource {
 public:
  explicit ImageFolderSource(std::vector<FrameStamp> frames, fs::path dir)
      : frames_(std::move(frames)), dir_(std::move(dir)) {}

  bool next(RecordedFrame& out) override {
    while (pos_ < frames_.size()) {
      const FrameStamp& f = frames_[pos_];
      out.image = cv::imread((dir_ / f.frame).string(), cv::IMREAD_UNCHANGED);
      out.index = pos_++;
      if (out.image.empty() || out.image.depth() != CV_8U ||
          (out.image.channels() != 1 && out.image.channels() != 3)) {
        ++stats_.skipped;
        last_skip_ = (dir_ / f.frame).string() + ": not an 8-bit grey or BGR image";
        continue;
      }
      out.t = f.t;
      out.name = f.frame;
      ++stats_.frames;
      return true;
    }
    return false;
  }
  Status rewind() override {
    pos_ = 0;
    return {};
  }
  std::uint64_t size() const override { return frames_.size(); }

 private:
  std::vector<FrameStamp> frames_;
  fs::path dir_;
  std::size_t pos_ = 0;
};

class VideoFileSource final : public FrameSource {
 public:
  VideoFileSource(fs::path path, std::vector<FrameStamp> stamps, double fps)
      : path_(std::move(path)), stamps_(std::move(stamps)), fps_(fps) {}

  Status open() {
    if (!cap_.open(path_.string())) return Error{path_.string() + ": cannot open as a video"};
    count_ = static_cast<std::uint64_t>(std::max(0.0, cap_.get(cv::CAP_PROP_FRAME_COUNT)));
    if (fps_ <= 0) fps_ = cap_.get(cv::CAP_PROP_FPS);
    if (stamps_.empty() && !(fps_ > 0)) {
      return Error{path_.string() + ": the video states no frame rate; give one (fps)"};
    }
    return {};
  }
  bool next(RecordedFrame& out) override {
    if (!stamps_.empty() && index_ >= stamps_.size()) return false;
    if (!cap_.read(out.image) || out.image.empty()) return false;
    out.index = index_;
    out.t = stamps_.empty() ? frame_time(index_, fps_) : stamps_[index_].t;
    out.name = stamps_.empty() ? std::to_string(index_) : stamps_[index_].frame;
    ++index_;
    ++stats_.frames;
    return true;
  }
  Status rewind() override {
    index_ = 0;
    cap_.release();
    return open();
  }
  std::uint64_t size() const override { return stamps_.empty() ? count_ : stamps_.size(); }

 private:
  fs::path path_;
  std::vector<FrameStamp> stamps_;
  double fps_;
  cv::VideoCapture cap_;
  std::uint64_t count_ = 0;
  std::uint64_t index_ = 0;
};

Result<std::vector<FrameStamp>> folder_frames(const FrameSourceParams& p) {
  std::vector<FrameStamp> frames;
  if (!p.timestamps_csv.empty()) {
    auto stamps = read_frame_stamps(p.timestamps_csv);
    if (!stamps) return stamps.error();
    for (const auto& s : *stamps) {
      if (!fs::is_regular_file(p.path / s.frame)) {
        return Error{p.timestamps_csv.string() + ": frame '" + s.frame + "' is not a file in " +
                     p.path.string()};
      }
    }
    return std::move(stamps.value());
  }
  if (!(p.fps > 0))
    return Error{p.path.string() + ": an image folder needs fps or a timestamps CSV"};
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(p.path)) {
    if (e.is_regular_file() && is_image_file(e.path()))
      names.push_back(e.path().filename().string());
  }
  std::sort(names.begin(), names.end());
  for (std::size_t i = 0; i < names.size(); ++i) frames.push_back({names[i], frame_time(i, p.fps)});
  return frames;
}

}  // namespace

Result<std::vector<FrameStamp>> read_frame_stamps(const fs::path& csv) {
  std::ifstream in(csv);
  if (!in) return Error{csv.string() + ": cannot open the timestamps CSV"};
  std::string line;
  if (!std::getline(in, line) || trim(line) != "frame,t_us") {
    return csv_error(csv, 1, "expected the header 'frame,t_us'");
  }
  std::vector<FrameStamp> rows;
  for (int n = 2; std::getline(in, line); ++n) {
    line = trim(line);
    if (line.empty()) continue;
    const auto comma = line.find(',');
    if (comma == std::string::npos || line.find(',', comma + 1) != std::string::npos) {
      return csv_error(csv, n, "expected two fields 'frame,t_us', got '" + line + "'");
    }
    const std::string name = trim(line.substr(0, comma));
    const std::string t = trim(line.substr(comma + 1));
    std::int64_t us = 0;
    const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), us);
    if (name.empty() || ec != std::errc{} || end != t.data() + t.size()) {
      return csv_error(csv, n, "expected a frame name and an integer t_us, got '" + line + "'");
    }
    if (!rows.empty() && Microseconds(us) < rows.back().t) {
      return csv_error(
          csv, n,
          "t_us goes backwards (" + t + " after " + std::to_string(rows.back().t.count()) + ")");
    }
    rows.push_back({name, Microseconds(us)});
  }
  if (rows.empty()) return csv_error(csv, 2, "expected at least one frame");
  return rows;
}

Result<std::unique_ptr<FrameSource>> open_frame_source(const FrameSourceParams& p) {
  if (!fs::exists(p.path)) return Error{p.path.string() + ": no such file or folder"};
  if (fs::is_directory(p.path)) {
    auto frames = folder_frames(p);
    if (!frames) return frames.error();
    if (frames->empty()) return Error{p.path.string() + ": the folder holds no images"};
    return std::unique_ptr<FrameSource>(new ImageFolderSource(std::move(frames.value()), p.path));
  }
  std::vector<FrameStamp> stamps;
  if (!p.timestamps_csv.empty()) {
    auto s = read_frame_stamps(p.timestamps_csv);
    if (!s) return s.error();
    stamps = std::move(s.value());
  }
  auto video = std::make_unique<VideoFileSource>(p.path, std::move(stamps), p.fps);
  if (Status s = video->open(); !s) return s.error();
  return std::unique_ptr<FrameSource>(std::move(video));
}

bool is_image_file(const fs::path& p) {
  static const std::set<std::string> kExt{".png",  ".jpg", ".jpeg", ".bmp", ".tif",
                                          ".tiff", ".pgm", ".ppm",  ".pnm", ".webp"};
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  return kExt.count(ext) > 0;
}

}  // namespace evfuse::vision
