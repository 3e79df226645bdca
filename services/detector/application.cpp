#include "application.hpp"

#include <array>

#include <nlohmann/json.hpp>

#include "detector_core.hpp"
#include "evfuse/dds/publisher.hpp"
#include "evfuse/dds/subscriber.hpp"
#include "evfuse/service/report.hpp"
#include "evfuse/service/runtime.hpp"
#include "evfuse/wire/detections.hpp"
#include "evfuse/wire/image.hpp"
#include "evfuse/wire/sequence.hpp"
#include "evfuse/wire/topics.hpp"
#include "params.hpp"

namespace evfuse::detector {

namespace {

using ImageSub = dds::Subscriber<wire::ImageTopic>;
using DetectionsPub = dds::Publisher<wire::DetectionsTopic>;
using wire::ImageCheck;

static_assert(kMaxDetections == wire::kMaxDetections, "DetectorCore and the IDL disagree");

/// @brief More than the sensor_reader history holds: one take empties the reader.
constexpr std::int32_t kTakeAtMost = 16;

/// @brief A DDS take on loan as the core's FrameBatch; remembers the check of the last copy.
class LoanedFrames : public FrameBatch {
 public:
  explicit LoanedFrames(ImageSub::Batch& b) : b_(b) {}
  std::size_t size() const override { return b_.size(); }
  FrameHeader header(std::size_t i) const override {
    const wire::Meta m = wire::meta_of(b_[i]).meta;
    return {m.stamp, m.seq, m.sensor_id};
  }
  bool copy(std::size_t i, cv::Mat& out) override {
    check_ = wire::from_msg(b_[i], out);
    return check_ == ImageCheck::kOk;
  }
  bool still_valid(std::size_t i) override { return b_.still_valid(i); }
  ImageCheck check() const { return check_; }

 private:
  ImageSub::Batch& b_;
  ImageCheck check_ = ImageCheck::kOk;
};

const char* reject_reason(ImageCheck c) {
  return c == ImageCheck::kBadEncoding ? "encoding is not MONO8 or BGR8" : wire::describe(c);
}

class Detector {
 public:
  Detector(const Params& p, service::Runtime& rt, ImageSub images, DetectionsPub out,
           std::unique_ptr<detect::Backend> backend)
      : p_(p),
        rt_(rt),
        images_(std::move(images)),
        out_(std::move(out)),
        core_(std::move(backend), source_bit(p.output.source),
              static_cast<std::size_t>(p.processing.stats_window_frames)) {}

  int run() {
    rt_.log().info("{} on {} -> {} (source {})", core_.backend().describe(), p_.input.image_topic,
                   p_.output.detections_topic, to_string(p_.output.source));
    rt_.health().set_detail(core_.health_detail());
    rt_.ready();
    while (!rt_.stop_requested()) {
      rt_.heartbeat();
      if (images_.wait(std::chrono::milliseconds(50))) step();
    }
    write_report();
    const CoreCounts& c = core_.counts();
    rt_.log().info("{} images received, {} processed, {} stale, {} overwritten, {} published",
                   c.received, c.processed, c.stale, c.overwritten, published_);
    return service::kExitOk;
  }

 private:
  // Every waiting image is taken at once and only the newest copied out of its loan; the loan
  // is returned before the backend runs (a loan must not outlive its writer, see dds::drain()).
  void step() {
    TakeResult r;
    ImageCheck check{};
    {
      auto batch = images_.take(kTakeAtMost);
      LoanedFrames frames(*batch);
      r = core_.take_newest(frames, frame_);
      check = frames.check();
    }
    std::uint64_t missing = 0;
    for (const std::uint64_t seq : r.sequence) missing += track(seq);
    rt_.health().add_drops(r.stale + missing);
    rt_.health().set_overwritten(images_.stats().overwritten);
    if (r.rejected) reject(check);
    if (r.frame) run_on(*r.frame);
    rt_.health().set_detail(core_.health_detail());
  }

  std::uint64_t track(std::uint64_t seq) {
    const wire::SequenceResult s = sequence_.process(seq);
    if (s.step == wire::SequenceStep::kRestart) {
      rt_.log().info("image sequence restarted at {} (the image writer restarted)", seq);
    }
    return s.missing;
  }

  void reject(ImageCheck check) {
    rt_.health().add_errors();
    ++rejected_[static_cast<std::size_t>(check)];
    if (core_.counts().rejected == 1) {
      rt_.log().warn("rejected an image: {} (further ones are only counted)", reject_reason(check));
    }
  }

  void run_on(const FrameHeader& image) {
    auto list = core_.detect(frame_, image);
    if (!list) {
      rt_.health().add_errors();
      if (core_.counts().errors == 1) {
        rt_.log().error("{} (further ones are only counted)", list.error().message);
      }
      return;
    }
    rt_.health().add_processed();
    if (publish(list.value())) rt_.health().record_latency(CommonClock::now() - image.stamp);
  }

  bool publish(const DetectionResult& r) {
    auto loan = out_.loan();
    if (!loan) {
      ++loan_failures_;
      rt_.health().add_drops();
      return false;
    }
    const wire::DetectionList list{
        {r.frame.stamp, r.frame.seq, r.frame.sensor_id}, r.source, r.detections};
    wire::to_msg(list, **loan);
    if (!out_.publish(std::move(*loan))) {
      ++write_failures_;
      return false;
    }
    ++published_;
    return true;
  }

  nlohmann::json stage(const StageStats& s) const {
    return {{"p50_ms", s.p50_ms}, {"p99_ms", s.p99_ms}, {"mean_ms", s.mean_ms}};
  }

  void write_report() {
    const CoreCounts& c = core_.counts();
    const nlohmann::json j = {
        {"model", core_.backend().describe()},
        {"source", to_string(p_.output.source)},
        {"frames_in", c.received},
        {"processed", c.processed},
        {"published", published_},
        {"stale", c.stale},
        {"overwritten", c.overwritten},
        {"sequence_gaps", sequence_.missing()},
        {"sequence_restarts", sequence_.restarts()},
        {"rejected_encoding", rejected_[static_cast<std::size_t>(ImageCheck::kBadEncoding)]},
        {"rejected_malformed", rejected_[static_cast<std::size_t>(ImageCheck::kMalformed)]},
        {"errors", c.errors},
        {"detections", c.detections},
        {"truncated_detections", c.truncated},
        {"loan_failures", loan_failures_},
        {"write_failures", write_failures_},
        {"stats_window_frames", p_.processing.stats_window_frames},
        {"letterbox", stage(core_.letterbox())},
        {"inference", stage(core_.inference())},
        {"decode", stage(core_.decode())}};
    if (Status s = service::write_report(p_.output.report_path, j); !s) {
      rt_.health().add_errors();
      rt_.log().error("{}", s.error().message);
    }
  }

  const Params& p_;
  service::Runtime& rt_;
  ImageSub images_;
  DetectionsPub out_;
  DetectorCore core_;
  cv::Mat frame_;
  wire::SequenceTracker sequence_;
  std::array<std::uint64_t, 4> rejected_{};  // by ImageCheck
  std::uint64_t published_ = 0, loan_failures_ = 0, write_failures_ = 0;
};

int start(const Params& p, service::Runtime& rt) {
  auto backend = detect::make_backend(p.detector);
  if (!backend) {
    rt.log().error("{}", backend.error().message);
    return service::kExitStartup;
  }
  auto images = ImageSub::create(rt.participant(), p.input.image_topic, "sensor_reader");
  auto out =
      DetectionsPub::create(rt.participant(), p.output.detections_topic, "detections_writer");
  if (!images || !out) {
    rt.log().error("{}", images ? out.error().message : images.error().message);
    return service::kExitStartup;
  }
  Detector app(p, rt, std::move(images.value()), std::move(out.value()),
               std::move(backend.value()));
  return app.run();
}

}  // namespace

int run(const service::ServiceArgs& args, service::StopSignal& stop) {
  return service::run<Params>(args, stop, start);
}

}  // namespace evfuse::detector
