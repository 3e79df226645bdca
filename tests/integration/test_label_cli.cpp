// `evfuse label` end to end on a simulated day recording (made at test time) with the shipped
// rgb model and the simulator's transform:
// (a) every triplet's event, RGB and blended frames share the frame's stamp (frames.csv and both
//     OpenLABEL files against rgb_timestamps.csv); the event frame equals `evfuse frames` pixel
//     for pixel, the RGB frame is the input file byte for byte, and the blend equals
//     (1 - alpha) * aligned event frame + alpha * RGB (alpha 0.5, round half to even) with the
//     aligned frame of `evfuse frames --calibration`;
// (b) the YOLO txt layout parses (io::read_yolo_txt) and holds exactly the OpenLABEL boxes of
//     each set, normalised; the manifest's counts are those of the label files; the labels read
//     back through `evfuse eval` against the simulator's ground truth: CAR AP50 of L-RGB >= 0.8,
//     of L-EB >= 0.7;
// (c) from an MCAP recording: the same recording replayed over DDS by evfuse-rgb_capture and
//     evfuse-event_driver (shared start), recorded by `evfuse record`, exported with
//     `evfuse mcap export --sensor-clock` (image stamps on the events' sensor clock) and labelled
//     gives the stamps and labels of the file-based dataset;
// (d) bad input (a calibration that maps the event view outside the RGB image, a recording
//     without motion, a missing model, an existing --out, a bad --split or --scenario): one line,
//     exit 2, no --out folder and no staging folder.
#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <thread>

#include <signal.h>

#include <opencv2/imgcodecs.hpp>

#include "evfuse/io/openlabel.hpp"
#include "evfuse/io/yolo.hpp"
#include "helpers.hpp"

namespace evfuse::it {
namespace {

namespace fs = std::filesystem;
using std::chrono::milliseconds;

const fs::path kModel = fs::path(EVFUSE_SOURCE_DIR) / "deploy/models/rgb.onnx";

/// One simulated recording and one dataset, shared by the tests of this file.
class Label : public ::testing::Test {
 protected:
  static fs::path root_, sim_, dataset_;

  static void SetUpTestSuite() {
    root_ = fs::temp_directory_path() / ("evfuse-it-label-" + std::to_string(getpid()));
    fs::create_directories(root_);
    sim_ = root_ / "sim";
    dataset_ = root_ / "dataset";
    const Outcome s =
        run_evfuse({"simulate", "--out", sim_.string(), "--seed", "4001", "--seconds", "6",
                    "--rgb-size", "960x600", "--rgb-fps", "4", "--objects", "18", "--quiet"},
                   milliseconds(300000));
    ASSERT_EQ(s.code, 0) << s.err;
    const Outcome l = label({"--out", dataset_.string(), "--json"});
    ASSERT_EQ(l.code, 0) << l.err;
  }
  static void TearDownTestSuite() { fs::remove_all(root_); }

  static Outcome label(std::vector<std::string> extra,
                       const std::string& calibration = "calibration_gt.yaml",
                       const std::string& rgb = "rgb",
                       const std::string& timestamps = "rgb_timestamps.csv") {
    std::vector<std::string> args = {
        "label",
        "--rgb",
        (sim_ / rgb).string(),
        "--rgb-timestamps",
        (sim_ / timestamps).string(),
        "--events",
        (sim_ / "events.raw").string(),
        "--calibration",
        calibration.front() == '/' ? calibration : (sim_ / calibration).string(),
        "--model",
        kModel.string(),
        "--quiet"};
    args.insert(args.end(), extra.begin(), extra.end());
    return run_evfuse(args, milliseconds(300000));
  }

  static nlohmann::json manifest() {
    return nlohmann::json::parse(read_text(dataset_ / "manifest.json"));
  }
};

fs::path Label::root_, Label::sim_, Label::dataset_;

struct TripletRow {
  std::string frame;
  std::int64_t index, t_us;
  std::string split;
};

std::vector<TripletRow> read_triplets(const fs::path& csv) {
  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "frame,index,t_us,split,scenario,event,rgb,blend");
  std::vector<TripletRow> rows;
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::vector<std::string> f;
    for (std::string cell; std::getline(ss, cell, ',');) f.push_back(cell);
    EXPECT_EQ(f.size(), 8u) << line;
    if (f.size() != 8) continue;
    EXPECT_EQ(f[4], "day");
    EXPECT_EQ(f[5], "frames/event/" + f[0] + ".png");
    EXPECT_EQ(f[6], "frames/rgb/" + f[0] + ".png");
    EXPECT_EQ(f[7], "frames/blend/" + f[0] + ".png");
    rows.push_back({f[0], std::stoll(f[1]), std::stoll(f[2]), f[3]});
  }
  return rows;
}

std::map<std::string, std::int64_t> read_stamps(const fs::path& csv) {
  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);
  std::map<std::string, std::int64_t> out;
  while (std::getline(in, line)) {
    const auto comma = line.find(',');
    out[fs::path(line.substr(0, comma)).stem().string()] = std::stoll(line.substr(comma + 1));
  }
  return out;
}

bool same_bytes(const fs::path& a, const fs::path& b) { return read_text(a) == read_text(b); }

TEST_F(Label, TripletsShareTheStampAndEqualTheStagesPixelForPixel) {
  const auto rows = read_triplets(dataset_ / "frames.csv");
  const auto stamps = read_stamps(sim_ / "rgb_timestamps.csv");
  ASSERT_GE(rows.size(), 10u);
  auto rgb = io::read_openlabel(dataset_ / "labels_rgb.json");
  auto eb = io::read_openlabel(dataset_ / "labels_eb.json");
  ASSERT_TRUE(rgb) << rgb.error().message;
  ASSERT_TRUE(eb) << eb.error().message;
  ASSERT_EQ(rgb->frames.size(), rows.size());
  ASSERT_EQ(eb->frames.size(), rows.size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    EXPECT_EQ(rows[i].t_us, stamps.at(rows[i].frame));
    EXPECT_EQ(rgb->frames[i].t.count(), rows[i].t_us);
    EXPECT_EQ(eb->frames[i].t.count(), rows[i].t_us);
    EXPECT_EQ(rgb->frames[i].index, rows[i].index);
    EXPECT_EQ(eb->frames[i].index, rows[i].index);
    EXPECT_EQ(rgb->frames[i].properties.at("scenario"), "day");
    EXPECT_EQ(rgb->frames[i].properties.at("split"), rows[i].split);
  }
  const fs::path event_view = root_ / "event_view", aligned = root_ / "aligned";
  ASSERT_EQ(
      run_evfuse({"frames", "--events", (sim_ / "events.raw").string(), "--rgb-timestamps",
                  (sim_ / "rgb_timestamps.csv").string(), "--out", event_view.string(), "--quiet"})
          .code,
      0);
  ASSERT_EQ(run_evfuse({"frames", "--events", (sim_ / "events.raw").string(), "--rgb-timestamps",
                        (sim_ / "rgb_timestamps.csv").string(), "--calibration",
                        (sim_ / "calibration_gt.yaml").string(), "--rgb-size", "960x600", "--out",
                        aligned.string(), "--quiet"})
                .code,
            0);
  for (const auto& row : rows) {
    const std::string png = row.frame + ".png";
    const cv::Mat ev = cv::imread((dataset_ / "frames/event" / png).string(), cv::IMREAD_UNCHANGED);
    const cv::Mat ref = cv::imread((event_view / png).string(), cv::IMREAD_UNCHANGED);
    ASSERT_FALSE(ev.empty());
    ASSERT_EQ(ev.size(), cv::Size(640, 480));
    EXPECT_EQ(cv::countNonZero(ev != ref), 0) << png;
    EXPECT_TRUE(same_bytes(dataset_ / "frames/rgb" / png, sim_ / "rgb" / png)) << png;
    const cv::Mat blend =
        cv::imread((dataset_ / "frames/blend" / png).string(), cv::IMREAD_UNCHANGED);
    const cv::Mat al = cv::imread((aligned / png).string(), cv::IMREAD_GRAYSCALE);
    const cv::Mat in = cv::imread((sim_ / "rgb" / png).string(), cv::IMREAD_COLOR);
    ASSERT_EQ(blend.type(), CV_8UC3);
    ASSERT_EQ(blend.size(), in.size());
    int wrong = 0;
    for (int y = 0; y < in.rows; ++y) {
      for (int x = 0; x < in.cols; ++x) {
        for (int c = 0; c < 3; ++c) {
          const double v = 0.5 * al.at<std::uint8_t>(y, x) + 0.5 * in.at<cv::Vec3b>(y, x)[c];
          wrong += blend.at<cv::Vec3b>(y, x)[c] != static_cast<int>(std::nearbyint(v));
        }
      }
    }
    EXPECT_EQ(wrong, 0) << png;
  }
}

/// The label set's boxes of one frame, normalised, in file order.
std::vector<io::YoloBox> normalised(const io::LabelFrame& f, cv::Size size, bool moving_only) {
  const std::vector<std::string> names = {"PEDESTRIAN", "BICYCLE", "CAR",    "MOTORCYCLE",
                                          "BUS",        "TRUCK",   "TRAILER"};
  std::vector<io::YoloBox> out;
  for (const auto& o : f.objects) {
    if (moving_only && !o.moving) continue;
    const int id = int(std::find(names.begin(), names.end(), o.type) - names.begin());
    out.push_back({id, o.box.x_center / size.width, o.box.y_center / size.height,
                   o.box.width / size.width, o.box.height / size.height});
  }
  return out;
}

TEST_F(Label, YoloLayoutAndManifestHoldTheOpenLabelBoxes) {
  auto rgb = io::read_openlabel(dataset_ / "labels_rgb.json");
  auto eb = io::read_openlabel(dataset_ / "labels_eb.json");
  ASSERT_TRUE(rgb && eb);
  EXPECT_EQ(eb->coordinate_frame, "event_pixels");
  EXPECT_EQ(rgb->coordinate_frame, "rgb_pixels");
  EXPECT_EQ(read_text(dataset_ / "yolo/classes.txt"),
            "PEDESTRIAN\nBICYCLE\nCAR\nMOTORCYCLE\nBUS\nTRUCK\nTRAILER\n");
  struct Set {
    const char* name;
    const io::LabelFile* labels;
    cv::Size size;
    bool moving_only;
    const char* frames;
  };
  const Set sets[] = {{"eb", &*eb, {640, 480}, false, "event"},
                      {"rgb", &*rgb, {960, 600}, false, "rgb"},
                      {"ef1", &*rgb, {960, 600}, true, "blend"},
                      {"ef2", &*rgb, {960, 600}, false, "blend"}};
  const nlohmann::json m = manifest();
  for (const Set& set : sets) {
    std::map<std::string, std::size_t> frames_per_split;
    for (const auto& f : set.labels->frames) {
      const std::string split = f.properties.at("split");
      const std::string stem = fs::path(f.image_file_name).stem().string();
      const fs::path dir = dataset_ / "yolo" / set.name;
      auto boxes = io::read_yolo_txt(dir / "labels" / split / (stem + ".txt"), 7);
      ASSERT_TRUE(boxes) << boxes.error().message;
      const auto expected = normalised(f, set.size, set.moving_only);
      ASSERT_EQ(boxes->size(), expected.size()) << set.name << " " << stem;
      for (std::size_t k = 0; k < expected.size(); ++k) {
        EXPECT_EQ((*boxes)[k].class_id, expected[k].class_id);
        EXPECT_NEAR((*boxes)[k].x_center, expected[k].x_center, 1e-6);
        EXPECT_NEAR((*boxes)[k].y_center, expected[k].y_center, 1e-6);
        EXPECT_NEAR((*boxes)[k].width, expected[k].width, 1e-6);
        EXPECT_NEAR((*boxes)[k].height, expected[k].height, 1e-6);
      }
      EXPECT_TRUE(same_bytes(dir / "images" / split / (stem + ".png"),
                             dataset_ / "frames" / set.frames / (stem + ".png")));
      ++frames_per_split[split];
    }
    for (const auto& [split, n] : frames_per_split) {
      EXPECT_EQ(m["splits"][split]["frames"].get<std::size_t>(), n) << split;
    }
    const std::string yaml = read_text(dataset_ / "yolo" / set.name / "data.yaml");
    EXPECT_NE(yaml.find("train: images/train\n"), std::string::npos) << yaml;
    EXPECT_NE(yaml.find("val: images/val\n"), std::string::npos) << yaml;
    EXPECT_NE(yaml.find("  2: CAR\n"), std::string::npos) << yaml;
  }
  for (const auto& [file, key] : {std::pair{&*rgb, "l_rgb"}, std::pair{&*eb, "l_eb"}}) {
    std::map<std::string, std::map<std::string, std::size_t>> counts;
    for (const auto& f : file->frames) {
      for (const auto& o : f.objects) ++counts[f.properties.at("split")][o.type];
    }
    for (const auto& [split, by_class] : counts) {
      for (const auto& [cls, n] : by_class) {
        EXPECT_EQ(m["splits"][split][key][cls].get<std::size_t>(), n) << split << " " << cls;
      }
    }
  }
  const auto total = m["frames"]["total"].get<std::size_t>();
  EXPECT_EQ(total, 24u);
  EXPECT_EQ(m["frames"]["kept"].get<std::size_t>(), rgb->frames.size());
  EXPECT_EQ(m["frames"]["kept"].get<std::size_t>() + m["excluded"].size(), total);
  ASSERT_GE(m["excluded"].size(), 1u);
  EXPECT_EQ(m["excluded"][0]["frame"], "000000.png");
  EXPECT_EQ(m["excluded"][0]["reason"], "no motion mask yet (first frame of the motion pipeline)");
}

/// The ground truth of the frames the dataset kept.
fs::path kept_ground_truth(const fs::path& gt, const io::LabelFile& kept, const fs::path& out) {
  auto all = io::read_openlabel(gt);
  EXPECT_TRUE(all) << all.error().message;
  io::LabelFile sub = *all;
  sub.frames.clear();
  for (const auto& f : all->frames) {
    for (const auto& k : kept.frames) {
      if (k.index == f.index) sub.frames.push_back(f);
    }
  }
  EXPECT_TRUE(io::write_openlabel(out, sub));
  return out;
}

double car_ap(const fs::path& gt, const fs::path& pred) {
  const Outcome e = run_evfuse({"eval", "--gt", gt.string(), "--pred", pred.string(), "--json"});
  EXPECT_EQ(e.code, 0) << e.err;
  const auto j = nlohmann::json::parse(e.out);
  return j["classes"]["CAR"]["ap"].get<double>();
}

TEST_F(Label, PseudoLabelsReadBackThroughEvalAgainstTheSimulatorsLabels) {
  auto rgb = io::read_openlabel(dataset_ / "labels_rgb.json");
  auto eb = io::read_openlabel(dataset_ / "labels_eb.json");
  ASSERT_TRUE(rgb && eb);
  const double ap_rgb =
      car_ap(kept_ground_truth(sim_ / "labels_rgb.json", *rgb, root_ / "gt_rgb.json"),
             dataset_ / "labels_rgb.json");
  const double ap_eb = car_ap(kept_ground_truth(sim_ / "labels_eb.json", *eb, root_ / "gt_eb.json"),
                              dataset_ / "labels_eb.json");
  std::cout << "L-RGB CAR AP50 " << ap_rgb << ", L-EB CAR AP50 " << ap_eb << "\n";
  EXPECT_GE(ap_rgb, 0.8);
  EXPECT_GE(ap_eb, 0.7);
}

#ifdef EVFUSE_HAVE_REPLAY_SERVICES
/// The services' YAML with `edits` (from -> to) applied, written into `dir`.
fs::path edited_config(const fs::path& dir, const std::string& name,
                       const std::vector<std::pair<std::string, std::string>>& edits) {
  std::string s = read_text(kConfigDir + "/" + name + ".yaml");
  for (const auto& [from, to] : edits) s = replace_once(s, from, to);
  std::ofstream(dir / (name + ".yaml")) << s;
  return dir / (name + ".yaml");
}

TEST_F(Label, FromAnMcapRecordingGivesTheStampsAndLabelsOfTheFiles) {
  const fs::path dir = root_ / "mcap";
  fs::create_directories(dir);
  const std::string rgb_topic = unique("rgb"), ev_topic = unique("events");
  const std::uint64_t ms = to_wire_ns(CommonClock::now()) / 1'000'000 + 4000;
  const std::string start_at =
      std::to_string(ms / 1000) + "." + std::to_string(1000 + ms % 1000).substr(1);
  const auto rgb_cfg = edited_config(
      dir, "rgb_capture",
      {{"../dds/evfuse_profiles.xml", kProfiles},
       {"source: aravis", "source: files"},
       {"path: \"\"", "path: " + (sim_ / "rgb").string()},
       {"timestamps_csv: \"\"", "timestamps_csv: " + (sim_ / "rgb_timestamps.csv").string()},
       {"wait_for_subscribers_s: 0 ", "wait_for_subscribers_s: 30 "},
       {"start_at_unix_s: 0 ", "start_at_unix_s: " + start_at + " "},
       {"topic: evfuse/rgb/image", "topic: " + rgb_topic}});
  const auto ev_cfg = edited_config(
      dir, "event_driver",
      {{"../dds/evfuse_profiles.xml", kProfiles},
       {"../../../shared/data/events/gen3_640x480.evt2.raw", (sim_ / "events.raw").string()},
       {"evfuse/events/packets", ev_topic},
       {"evfuse/events/triggers", unique("triggers")},
       {"wait_for_subscribers_s: 5.0", "wait_for_subscribers_s: 30"},
       {"start_at_unix_s: 0 ", "start_at_unix_s: " + start_at + " "},
       {"match_settle_s: 0.5", "match_settle_s: 0"}});
  const fs::path mcap = dir / "rec.mcap";
  auto rec =
      start({kEvfuse, "record", "--topics", rgb_topic + ":Image," + ev_topic + ":EventPacket",
             "--out", mcap.string(), "--profiles", kProfiles, "--progress", "0"});
  auto rgb = start({service_binary("rgb_capture"), "--config", rgb_cfg.string()});
  auto driver = start({service_binary("event_driver"), "--config", ev_cfg.string()});
  EXPECT_EQ(rgb.wait(milliseconds(60000)), 0) << rgb.err();
  EXPECT_EQ(driver.wait(milliseconds(60000)), 0) << driver.err();
  std::this_thread::sleep_for(milliseconds(500));
  rec.signal(SIGINT);
  ASSERT_EQ(rec.wait(milliseconds(30000)), 0) << rec.err();
  const Outcome images =
      run_evfuse({"mcap", "export", mcap.string(), "--topic", rgb_topic, "--sensor-clock", ev_topic,
                  "--out", (dir / "rgb").string(), "--json"});
  ASSERT_EQ(images.code, 0) << images.err;
  EXPECT_EQ(nlohmann::json::parse(images.out)["messages"], 24);
  const Outcome events = run_evfuse(
      {"mcap", "export", mcap.string(), "--topic", ev_topic, "--out", (dir / "ev").string()});
  ASSERT_EQ(events.code, 0) << events.err;
  const Outcome l = run_evfuse(
      {"label", "--rgb", (dir / "rgb").string(), "--rgb-timestamps",
       (dir / "rgb/timestamps.csv").string(), "--events", (dir / "ev/events.raw").string(),
       "--calibration", (sim_ / "calibration_gt.yaml").string(), "--model", kModel.string(),
       "--out", (dir / "dataset").string(), "--quiet"},
      milliseconds(300000));
  ASSERT_EQ(l.code, 0) << l.err;
  const auto stamps = read_stamps(sim_ / "rgb_timestamps.csv");
  std::int64_t worst = 0;
  for (const auto& [stem, t] : read_stamps(dir / "rgb/timestamps.csv")) {
    worst = std::max(worst, std::abs(t - stamps.at(stem)));
  }
  std::cout << "largest stamp difference after the sensor-clock mapping: " << worst << " us\n";
  // Both replays stamp by one schedule (start + recording time): the mapping is exact.
  EXPECT_EQ(worst, 0);
  for (const char* name : {"labels_rgb.json", "labels_eb.json"}) {
    auto from_files = io::read_openlabel(dataset_ / name);
    auto from_mcap = io::read_openlabel(dir / "dataset" / name);
    ASSERT_TRUE(from_files && from_mcap);
    ASSERT_EQ(from_mcap->frames.size(), from_files->frames.size()) << name;
    for (std::size_t i = 0; i < from_files->frames.size(); ++i) {
      const auto& a = from_files->frames[i];
      const auto& b = from_mcap->frames[i];
      EXPECT_EQ(a.index, b.index);
      EXPECT_EQ(a.t, b.t);
      ASSERT_EQ(a.objects.size(), b.objects.size()) << name << " frame " << a.index;
      for (std::size_t k = 0; k < a.objects.size(); ++k) {
        EXPECT_EQ(a.objects[k].box, b.objects[k].box) << name << " frame " << a.index;
        EXPECT_EQ(a.objects[k].moving, b.objects[k].moving) << name << " frame " << a.index;
      }
      const std::string png = fs::path(a.image_file_name).filename().string();
      const cv::Mat ea =
          cv::imread((dataset_ / "frames/event" / png).string(), cv::IMREAD_UNCHANGED);
      const cv::Mat eb =
          cv::imread((dir / "dataset/frames/event" / png).string(), cv::IMREAD_UNCHANGED);
      ASSERT_EQ(ea.size(), eb.size());
      EXPECT_EQ(cv::countNonZero(ea != eb), 0) << png;
    }
  }
}
#endif

/// One line on stderr, exit 2, nothing at --out and no staging folder beside it.
void expect_refused(const Outcome& r, const fs::path& out, const std::string& message) {
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find(message), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_FALSE(fs::exists(out));
  for (const auto& e : fs::directory_iterator(out.parent_path())) {
    EXPECT_EQ(e.path().filename().string().find("." + out.filename().string()), std::string::npos)
        << e.path();
  }
}

TEST_F(Label, BadInputIsOneErrorAndNothingIsWritten) {
  const fs::path bad = root_ / "bad";
  fs::create_directories(bad);
  const fs::path out = bad / "out";
  std::ofstream(bad / "far.yaml") << "transform: [1, 0, 5000, 0, 1, 0, 0, 0, 1]\n";
  expect_refused(label({"--out", out.string()}, (bad / "far.yaml").string()), out,
                 "maps 0.0 % of the 640x480 event view into the 960x600 RGB image");
  const fs::path still = sim_ / "still";
  fs::create_directories(still);
  std::ofstream csv(sim_ / "still.csv");
  csv << "frame,t_us\n";
  for (const auto& [stem, t] : read_stamps(sim_ / "rgb_timestamps.csv")) {
    fs::copy_file(sim_ / "rgb/000007.png", still / (stem + ".png"));
    csv << stem << ".png," << t << "\n";
  }
  csv.close();
  expect_refused(label({"--out", out.string()}, "calibration_gt.yaml", "still", "still.csv"), out,
                 "no moving object in the recording");
  std::vector<std::string> missing = {"label",
                                      "--rgb",
                                      (sim_ / "rgb").string(),
                                      "--rgb-timestamps",
                                      (sim_ / "rgb_timestamps.csv").string(),
                                      "--events",
                                      (sim_ / "events.raw").string(),
                                      "--calibration",
                                      (sim_ / "calibration_gt.yaml").string(),
                                      "--model",
                                      (bad / "missing.onnx").string(),
                                      "--out",
                                      out.string()};
  expect_refused(run_evfuse(missing), out,
                 "--model " + (bad / "missing.onnx").string() + ": no such file");
  expect_refused(label({"--out", out.string(), "--split", "day:train=0.5"}), out,
                 "--split 'day:train=0.5': the shares sum to 0.500000, expected 1");
  expect_refused(label({"--out", out.string(), "--scenario", "dusk"}), out,
                 "--scenario 'dusk': expected day, night-lit or night-dark");
  fs::create_directories(out);
  const Outcome exists = label({"--out", out.string()});
  EXPECT_EQ(exists.code, 2);
  EXPECT_NE(exists.err.find("exists (choose a new folder)"), std::string::npos) << exists.err;
  EXPECT_TRUE(fs::is_empty(out));
}

}  // namespace
}  // namespace evfuse::it
