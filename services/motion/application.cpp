#include "application.hpp"

#include <array>
#include <optional>

#include <nlohmann/json.hpp>
#include <opencv2/core/utility.hpp>

#include "evfuse/dds/publisher.hpp"
#include "evfuse/dds/subscriber.hpp"
#include "evfuse/service/report.hpp"
#include "evfuse/service/runtime.hpp"
#include "evfuse/vision/motion.hpp"
#include "evfuse/wire/image.hpp"
#include "evfuse/wire/sequence.hpp"
#include "evfuse/wire/topics.hpp"
#include "params.hpp"

namespace evfuse::motion {

namespace {

using ImageSub = dds::Subscriber<wire::ImageTopic>;
using ImagePub = dds::Publisher<wire::ImageTopic>;
using wire::ImageCheck;

/// @brief What a mask inherits from its source image, so consumers can pair the two.
struct ImageOrigin {
  Timestamp stamp{};
  std::uint32_t source_frame_id = 0;
};

/// @brief A publisher with its own header sequence counter.
struct MaskOutput {
  ImagePub pub;
  std::uint64_t seq = 0;
};

struct Counters {
  std::uint64_t frames_in = 0, masks_out = 0, difference_out = 0, warmup = 0, skipped = 0,
                loan_failures = 0, compensated = 0;
  std::array<std::uint64_t, 4> checks{};  // indexed by ImageCheck
  double moving_sum = 0, difference_sum = 0;
  std::uint64_t ready = 0;
};

const char* reject_reason(ImageCheck c) {
  switch (c) {
    case ImageCheck::kBadEncoding:
      return "encoding is not MONO8 or BGR8";
    case ImageCheck::kBadSize:
      return "size differs from input.width x input.height";
    default:
      return wire::describe(c);
  }
}

class Motion {
 public:
  Motion(const Params& p, service::Runtime& rt, ImageSub images, ImagePub masks,
         std::optional<ImagePub> difference)
      : p_(p),
        rt_(rt),
        images_(std::move(images)),
        masks_{std::move(masks)},
        pipeline_(p.motion),
        size_(p.input.width, p.input.height) {
    if (difference) difference_.emplace(MaskOutput{std::move(*difference)});
  }

  int run() {
    rt_.ready();
    while (!rt_.stop_requested()) {
      rt_.heartbeat();
      if (images_.wait(std::chrono::milliseconds(50))) take_images();
    }
    write_report();
    rt_.log().info(
        "{} images received, {} masks published, {} rejected, {} skipped (stale), {} missing",
        c_.frames_in, c_.masks_out, c_.frames_in - c_.skipped - c_.checks[0], c_.skipped,
        sequence_.missing());
    return service::kExitOk;
  }

 private:
  // The newest waiting image (or, without skip_stale, the oldest) is converted to grey out of
  // its loan, and the loan returned before any processing: the loan must not outlive its writer
  // (see dds::drain()). Overwritten samples are counted by the reader and then show as gaps.
  void take_images() {
    for (int n = 0; n < 4; ++n) {
      ImageCheck check{};
      std::uint64_t seq = 0;
      ImageOrigin origin;
      {
        auto batch = images_.take(p_.input.skip_stale ? 8 : 1);
        if (batch->empty()) break;
        const std::size_t last = batch->size() - 1;
        for (std::size_t i = 0; i < last; ++i) {
          const std::uint64_t skipped_seq = wire::meta_of((*batch)[i]).meta.seq;
          if (batch->still_valid(i)) skip(skipped_seq);
        }
        const wire::ImageMeta meta = wire::meta_of((*batch)[last]);
        seq = meta.meta.seq;
        origin = {meta.meta.stamp, meta.source_frame_id};
        check = wire::gray_from_msg((*batch)[last], size_, gray_);
        if (!batch->still_valid(last)) continue;
      }
      accept(check, seq, origin);
    }
    rt_.health().set_overwritten(images_.stats().overwritten);
  }

  void skip(std::uint64_t seq) {
    ++c_.frames_in;
    ++c_.skipped;
    track_sequence(seq);
    rt_.health().add_drops();
  }

  void track_sequence(std::uint64_t seq) {
    const wire::SequenceResult r = sequence_.process(seq);
    rt_.health().add_drops(r.missing);
    if (r.step == wire::SequenceStep::kRestart) {
      pipeline_.reset();  // the image writer restarted: the history belongs to another stream
      rt_.log().info("image sequence restarted at {}: motion history reset", seq);
    }
  }

  void accept(ImageCheck check, std::uint64_t seq, const ImageOrigin& origin) {
    ++c_.frames_in;
    track_sequence(seq);
    const auto k = static_cast<std::size_t>(check);
    if (++c_.checks[k] == 1 && check != ImageCheck::kOk) {
      rt_.log().warn("rejected image seq {}: {} (further ones are only counted)", seq,
                     reject_reason(check));
    }
    if (check != ImageCheck::kOk) {
      rt_.health().add_errors();
      return;
    }
    process(origin);
  }

  void process(const ImageOrigin& origin) {
    const vision::MotionResult& r = pipeline_.process(gray_);
    if (r.ready) {
      ++c_.ready;
      c_.moving_sum += r.diagnostics.moving_fraction;
      c_.difference_sum += r.diagnostics.difference_fraction;
      if (r.diagnostics.camera.compensated) ++c_.compensated;
    } else {
      ++c_.warmup;
    }
    if (publish(masks_, r.mask, origin)) {
      ++c_.masks_out;
      rt_.health().record_latency(CommonClock::now() - origin.stamp);
    }
    if (difference_ && publish(*difference_, r.difference, origin)) ++c_.difference_out;
    rt_.health().add_processed();
  }

  bool publish(MaskOutput& out, const cv::Mat& mask, const ImageOrigin& origin) {
    auto loan = out.pub.loan();
    if (!loan) {
      ++c_.loan_failures;
      rt_.health().add_drops();
      return false;
    }
    wire::to_msg(
        mask,
        {{origin.stamp, out.seq, p_.output.sensor_id}, Microseconds(0), origin.source_frame_id},
        **loan);
    if (!out.pub.publish(std::move(*loan))) return false;
    ++out.seq;
    return true;
  }

  void write_report() {
    const auto mean = [this](double sum) {
      return c_.ready == 0 ? 0.0 : sum / static_cast<double>(c_.ready);
    };
    const nlohmann::json j = {
        {"frames_in", c_.frames_in},
        {"masks_out", c_.masks_out},
        {"difference_masks_out", c_.difference_out},
        {"warmup_masks", c_.warmup},
        {"sequence_gaps", sequence_.missing()},
        {"sequence_restarts", sequence_.restarts()},
        {"skipped_stale", c_.skipped},
        {"overwritten", images_.stats().overwritten},
        {"rejected_encoding", c_.checks[static_cast<std::size_t>(ImageCheck::kBadEncoding)]},
        {"rejected_size", c_.checks[static_cast<std::size_t>(ImageCheck::kBadSize)]},
        {"rejected_malformed", c_.checks[static_cast<std::size_t>(ImageCheck::kMalformed)]},
        {"loan_failures", c_.loan_failures},
        {"stabilised_frames", c_.compensated},
        {"mean_moving_fraction", mean(c_.moving_sum)},
        {"mean_difference_fraction", mean(c_.difference_sum)}};
    if (Status s = service::write_report(p_.output.report_path, j); !s) {
      rt_.health().add_errors();
      rt_.log().error("{}", s.error().message);
    }
  }

  const Params& p_;
  service::Runtime& rt_;
  ImageSub images_;
  MaskOutput masks_;
  std::optional<MaskOutput> difference_;
  vision::MotionPipeline pipeline_;
  cv::Size size_;
  cv::Mat gray_;
  Counters c_;
  wire::SequenceTracker sequence_;
};

int start(const Params& p, service::Runtime& rt) {
  cv::setNumThreads(p.processing.opencv_threads == 0 ? -1 : p.processing.opencv_threads);
  auto images = ImageSub::create(rt.participant(), p.input.image_topic, "sensor_reader");
  auto masks = ImagePub::create(rt.participant(), p.output.mask_topic, "sensor_writer");
  if (!images || !masks) {
    rt.log().error("{}", images ? masks.error().message : images.error().message);
    return service::kExitStartup;
  }
  std::optional<ImagePub> difference;
  if (!p.output.difference_topic.empty()) {
    auto d = ImagePub::create(rt.participant(), p.output.difference_topic, "sensor_writer");
    if (!d) {
      rt.log().error("{}", d.error().message);
      return service::kExitStartup;
    }
    difference.emplace(std::move(d.value()));
  }
  Motion app(p, rt, std::move(images.value()), std::move(masks.value()), std::move(difference));
  return app.run();
}

}  // namespace

int run(const service::ServiceArgs& args, service::StopSignal& stop) {
  return service::run<Params>(args, stop, start);
}

}  // namespace evfuse::motion
