#include "playback/records.hpp"

namespace evfuse::playback {

using json = nlohmann::ordered_json;

json meta_json(const wire::Meta& m) {
  return {
      {"stamp_ns", m.stamp.time_since_epoch().count()}, {"seq", m.seq}, {"sensor_id", m.sensor_id}};
}

json health_json(const wire::HealthReport& h) {
  return {{"header", meta_json(h.meta)},
          {"service", h.service},
          {"state", h.state},
          {"period_s", h.period_s},
          {"rate_hz", h.rate_hz},
          {"latency_p50_ms", h.latency_p50_ms},
          {"latency_p99_ms", h.latency_p99_ms},
          {"processed", h.processed},
          {"drops", h.drops},
          {"errors", h.errors},
          {"overwritten", h.overwritten},
          {"detail", h.detail}};
}

json extrinsic_json(const wire::Meta& meta, const wire::Extrinsic& e) {
  const cv::Matx33d& m = e.transform.matrix();
  return {{"header", meta_json(meta)},
          {"transform",
           {m(0, 0), m(0, 1), m(0, 2), m(1, 0), m(1, 1), m(1, 2), m(2, 0), m(2, 1), m(2, 2)}},
          {"reprojection_error_px", e.reprojection_error_px},
          {"status", static_cast<int>(e.quality)},
          {"inliers", e.inliers}};
}

std::string sources_text(std::uint32_t s) {
  std::string out;
  if (s & 1U) out += "rgb";
  if (s & 2U) out += out.empty() ? "events" : "+events";
  if (s & 4U) out += out.empty() ? "blended" : "+blended";
  return out.empty() ? "none" : out;
}

io::LabelFrame label_frame(const wire::Meta& m, std::size_t index) {
  io::LabelFrame f;
  f.index = static_cast<std::int64_t>(index);
  f.t = std::chrono::duration_cast<Microseconds>(m.stamp.time_since_epoch());
  return f;
}

namespace {

io::LabelObject box_label(const Box& b, float score, std::uint32_t class_id,
                          const detect::ClassMap& classes, std::size_t n) {
  io::LabelObject l;
  l.type = classes.name(static_cast<int>(class_id));
  l.uid = "obj_" + std::to_string(n);
  l.name = l.type + "_" + std::to_string(n);
  l.box = {b.x + b.width / 2, b.y + b.height / 2, b.width, b.height};
  l.score = score;
  return l;
}

}  // namespace

io::LabelObject detection_label(const Detection& d, const detect::ClassMap& classes,
                                std::size_t n) {
  return box_label(d.box, d.score, d.class_id, classes, n);
}

io::LabelObject fused_label(const FusedObject& o, const detect::ClassMap& classes, std::size_t n) {
  io::LabelObject l = box_label(o.box, o.score, o.class_id, classes, n);
  if (o.track_id > 0) l.uid = "track_" + std::to_string(o.track_id);
  l.attributes["source"] = sources_text(o.sources);
  l.numbers = {{"track_id", static_cast<double>(o.track_id)}, {"vx", o.vx}, {"vy", o.vy}};
  return l;
}

}  // namespace evfuse::playback
