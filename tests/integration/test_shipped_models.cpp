// The shipped demo models (deploy/models/rgb.onnx, eb.onnx) on a simulator scene none of them was
// trained on (day, seed 1001; tools/make_detector_data.sh trains on seeds 1..60): the `rgb` model
// finds the cars and buses of an RGB frame, the `eb` model the moving cars of the aligned 5 ms
// event frame of the same instant (`evfuse frames`, the event_frames service's core), each
// matched one to one at IoU >= 0.5 with a mean IoU asserted. Also checks `evfuse frames` itself:
// one MONO8 frame per RGB stamp, and a frame equal to the filter chain + polarity accumulation
// + alignment composed here from common/events.

#include <algorithm>
#include <iostream>
#include <optional>

#include <opencv2/imgcodecs.hpp>

#include "evfuse/calib/config.hpp"
#include "evfuse/detect/backend.hpp"
#include "evfuse/events/accumulator.hpp"
#include "evfuse/events/alignment.hpp"
#include "evfuse/events/filter_chain.hpp"
#include "evfuse/io/openlabel.hpp"
#include "evfuse/io/reader.hpp"
#include "helpers.hpp"

namespace evfuse::it {
namespace {

namespace fs = std::filesystem;

const fs::path kModels = EVFUSE_SOURCE_DIR "/deploy/models";
constexpr int kFrame = 6;  // t = 1.52 s: traffic is moving

std::optional<fs::path> g_scene;

/// A 2 s held-out day scene (4 fps) with its aligned event frames, made once per process.
const fs::path& scene() {
  if (!g_scene) {
    const auto d = fs::temp_directory_path() / ("evfuse-it-models-" + std::to_string(getpid()));
    const Outcome sim =
        run_evfuse({"simulate", "--out", d.string(), "--seed", "1001", "--seconds", "2",
                    "--rgb-size", "960x600", "--rgb-fps", "4", "--objects", "18", "--quiet"});
    EXPECT_EQ(sim.code, 0) << sim.err;
    const Outcome frames = run_evfuse(
        {"frames", "--events", (d / "events.raw").string(), "--rgb-timestamps",
         (d / "rgb_timestamps.csv").string(), "--calibration", (d / "calibration_gt.yaml").string(),
         "--rgb-size", "960x600", "--out", (d / "eb").string(), "--json", "--quiet"});
    EXPECT_EQ(frames.code, 0) << frames.err;
    g_scene = d;
  }
  return *g_scene;
}

struct Cleanup : ::testing::Environment {
  void TearDown() override {
    if (g_scene) fs::remove_all(*g_scene);
  }
};
const auto* const g_cleanup = ::testing::AddGlobalTestEnvironment(new Cleanup);

double iou(const Box& a, const Box& b) {
  const double ix =
      std::max(0.0, std::min<double>(a.x + a.width, b.x + b.width) - std::max<double>(a.x, b.x));
  const double iy =
      std::max(0.0, std::min<double>(a.y + a.height, b.y + b.height) - std::max<double>(a.y, b.y));
  const double inter = ix * iy;
  return inter / (a.width * a.height + b.width * b.height - inter);
}

struct Match {
  int gt = 0;
  int found = 0;
  double mean_iou = 0;
};

/// Greedy one-to-one matching of detections (by score) to the frame's objects of `cls`.
Match match(const std::vector<Detection>& dets, const detect::ClassMap& classes,
            const io::LabelFrame& frame, const std::string& cls, bool moving_only) {
  std::vector<Box> gt;
  for (const auto& o : frame.objects) {
    if (o.type != cls || (moving_only && !o.moving)) continue;
    gt.push_back({static_cast<float>(o.box.x_center - o.box.width / 2),
                  static_cast<float>(o.box.y_center - o.box.height / 2),
                  static_cast<float>(o.box.width), static_cast<float>(o.box.height)});
  }
  Match m{static_cast<int>(gt.size()), 0, 0};
  std::vector<bool> used(gt.size(), false);
  for (const auto& d : dets) {
    if (classes.name(static_cast<int>(d.class_id)) != cls) continue;
    int best = -1;
    double best_iou = 0.5;
    for (std::size_t i = 0; i < gt.size(); ++i) {
      if (!used[i] && iou(d.box, gt[i]) >= best_iou)
        best = static_cast<int>(i), best_iou = iou(d.box, gt[i]);
    }
    if (best < 0) continue;
    used[static_cast<std::size_t>(best)] = true;
    ++m.found;
    m.mean_iou += best_iou;
  }
  if (m.found > 0) m.mean_iou /= m.found;
  return m;
}

io::LabelFrame labelled_frame() {
  auto labels = io::read_openlabel(scene() / "labels_rgb.json");
  EXPECT_TRUE(labels.ok()) << labels.error().message;
  for (const auto& f : labels->frames) {
    if (f.index == kFrame) return f;
  }
  ADD_FAILURE() << "frame " << kFrame << " missing";
  return {};
}

std::unique_ptr<detect::Backend> load(const std::string& name) {
  detect::OnnxParams p;
  p.model = kModels / (name + ".onnx");
  auto b = detect::make_onnx_backend(p);
  EXPECT_TRUE(b.ok()) << (b.ok() ? "" : b.error().message);
  return b.ok() ? std::move(b.value()) : nullptr;
}

TEST(ShippedModels, RgbFindsCarsAndBusesOfAHeldOutFrame) {
  const auto backend = load("rgb");
  ASSERT_NE(backend, nullptr);
  const cv::Mat image = cv::imread((scene() / "rgb" / "000006.png").string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(image.empty());
  const auto dets = backend->detect(image);
  const auto frame = labelled_frame();
  const Match cars = match(dets, backend->classes(), frame, "CAR", false);
  const Match buses = match(dets, backend->classes(), frame, "BUS", false);
  std::cout << "rgb: cars " << cars.found << " of " << cars.gt << " (mean IoU " << cars.mean_iou
            << "), buses " << buses.found << " of " << buses.gt << " (mean IoU " << buses.mean_iou
            << "), " << dets.size() << " detections\n";
  ASSERT_GE(cars.gt, 10);
  ASSERT_GE(buses.gt, 1);
  EXPECT_GE(cars.found, cars.gt * 8 / 10) << cars.found << " of " << cars.gt << " cars";
  EXPECT_EQ(buses.found, buses.gt);
  EXPECT_GE(cars.mean_iou, 0.75);
  EXPECT_GE(buses.mean_iou, 0.75);
  EXPECT_LE(dets.size(), static_cast<std::size_t>(frame.objects.size() * 3 / 2));
}

TEST(ShippedModels, EbFindsMovingCarsOfTheAlignedEventFrame) {
  const auto backend = load("eb");
  ASSERT_NE(backend, nullptr);
  const cv::Mat image = cv::imread((scene() / "eb" / "000006.png").string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(image.type(), CV_8UC1);
  const auto dets = backend->detect(image);
  const Match cars = match(dets, backend->classes(), labelled_frame(), "CAR", true);
  std::cout << "eb: moving cars " << cars.found << " of " << cars.gt << " (mean IoU "
            << cars.mean_iou << "), " << dets.size() << " detections\n";
  ASSERT_GE(cars.gt, 5);
  EXPECT_GE(cars.found, cars.gt * 6 / 10) << cars.found << " of " << cars.gt << " moving cars";
  EXPECT_GE(cars.mean_iou, 0.6);
}

TEST(Frames, OneFramePerStampEqualToTheComposedChain) {
  const fs::path& d = scene();
  auto labels = io::read_openlabel(d / "labels_rgb.json");
  ASSERT_TRUE(labels.ok());
  ASSERT_EQ(labels->frames.size(), 8u);
  for (const auto& f : labels->frames) {
    const cv::Mat m = cv::imread((d / "eb" / f.image_file_name).string(), cv::IMREAD_UNCHANGED);
    ASSERT_EQ(m.type(), CV_8UC1) << f.image_file_name;
    ASSERT_EQ(m.size(), cv::Size(960, 600));
  }
  // Recompose frame kFrame: paper filter (deploy/config/event_frames.yaml), [t - 5 ms, t).
  io::EventFileReader reader;
  ASSERT_TRUE(reader.open(d / "events.raw").ok());
  std::vector<Event> all;
  std::vector<TriggerEvent> triggers;
  while (!reader.eof()) ASSERT_TRUE(reader.read_next(all, triggers).ok());
  events::SpatiotemporalFilter::Params st;
  st.sensor = {640, 480};
  st.radius_x = 2;
  st.radius_y = 2;
  st.window = Microseconds(10'000);
  st.min_events = 30;
  events::FilterChainParams fp;
  fp.spatiotemporal = st;
  events::FilterChain chain(fp);
  std::vector<Event> kept;
  chain.process(all, kept);
  const Microseconds t = labels->frames[kFrame].t;
  const auto window = events::events_in_window(kept, t, Microseconds(5'000));
  cv::Mat polarity;
  events::render_polarity(window, {640, 480}, polarity);
  events::EventAligner::Params ap;
  ap.event_size = {640, 480};
  ap.rgb_size = {960, 600};
  auto transform = calib::read_transform_yaml(d / "calibration_gt.yaml");
  ASSERT_TRUE(transform.ok());
  ap.transform = *transform;
  cv::Mat aligned;
  events::EventAligner(ap).warp(polarity, aligned);
  const cv::Mat written = cv::imread((d / "eb" / "000006.png").string(), cv::IMREAD_UNCHANGED);
  EXPECT_EQ(cv::countNonZero(written != aligned), 0);
  EXPECT_GT(cv::countNonZero(aligned != 127), 100);
}

TEST(Frames, BadInputIsOneLineAndExit2) {
  const fs::path& d = scene();
  const std::string csv = (d / "rgb_timestamps.csv").string();
  const std::string events = (d / "events.raw").string();
  TempDir out;
  const auto one_line = [](const Outcome& r, const std::string& part) {
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_NE(r.err.find(part), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  };
  one_line(run_evfuse({"frames", "--events", (d / "none.raw").string(), "--rgb-timestamps", csv,
                       "--out", (out.path / "a").string()}),
           "none.raw");
  one_line(run_evfuse({"frames", "--events", events, "--rgb-timestamps", csv, "--rgb-size", "12",
                       "--out", (out.path / "b").string()}),
           "--rgb-size '12': expected WxH");
  one_line(run_evfuse({"frames", "--events", events, "--rgb-timestamps", events, "--out",
                       (out.path / "c").string()}),
           "events.raw");
  EXPECT_FALSE(fs::exists(out.path / "b"));
}

}  // namespace
}  // namespace evfuse::it
