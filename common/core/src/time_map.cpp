#include "evfuse/core/time_map.hpp"

#include <algorithm>
#include <cmath>
#include <iterator>

namespace evfuse {

bool TimeMap::add(std::uint64_t stamp_ns, Microseconds t) {
  if (newest_ && (stamp_ns <= newest_->stamp_ns || t.count() <= newest_->t_us)) return false;
  newest_ = Anchor{stamp_ns, t.count()};
  if (anchors_.empty() || t.count() - anchors_.back().t_us >= spacing_.count()) {
    anchors_.push_back(*newest_);
    if (anchors_.size() > max_anchors_) anchors_.pop_front();
  }
  return true;
}

std::vector<TimeMap::Anchor> TimeMap::points() const {
  std::vector<Anchor> pts(anchors_.begin(), anchors_.end());
  if (pts.back().stamp_ns != newest_->stamp_ns) pts.push_back(*newest_);
  return pts;
}

std::optional<Microseconds> TimeMap::to_sensor(std::uint64_t stamp_ns) const {
  if (!newest_) return std::nullopt;
  const std::vector<Anchor> pts = points();
  if (pts.size() == 1) {
    const auto ds =
        static_cast<std::int64_t>(stamp_ns) - static_cast<std::int64_t>(pts[0].stamp_ns);
    return Microseconds(pts[0].t_us + ds / 1000);
  }
  // Segment [a, b] holding the stamp (the first or last one extrapolates).
  auto it = std::upper_bound(pts.begin(), pts.end(), stamp_ns,
                             [](std::uint64_t s, const Anchor& x) { return s < x.stamp_ns; });
  const auto i = std::clamp<std::ptrdiff_t>(std::distance(pts.begin(), it) - 1, 0,
                                            static_cast<std::ptrdiff_t>(pts.size()) - 2);
  const Anchor& a = pts[static_cast<std::size_t>(i)];
  const Anchor& b = pts[static_cast<std::size_t>(i) + 1];
  const double rate = static_cast<double>(b.t_us - a.t_us) /
                      (static_cast<double>(b.stamp_ns) - static_cast<double>(a.stamp_ns));
  const double ds = static_cast<double>(stamp_ns) - static_cast<double>(a.stamp_ns);
  return Microseconds(a.t_us + static_cast<std::int64_t>(std::llround(ds * rate)));
}

std::optional<std::uint64_t> TimeMap::to_common(Microseconds t) const {
  if (!newest_) return std::nullopt;
  const std::vector<Anchor> pts = points();
  if (pts.size() == 1) {
    return static_cast<std::uint64_t>(static_cast<std::int64_t>(pts[0].stamp_ns) +
                                      (t.count() - pts[0].t_us) * 1000);
  }
  auto it = std::upper_bound(pts.begin(), pts.end(), t.count(),
                             [](std::int64_t v, const Anchor& x) { return v < x.t_us; });
  const auto i = std::clamp<std::ptrdiff_t>(std::distance(pts.begin(), it) - 1, 0,
                                            static_cast<std::ptrdiff_t>(pts.size()) - 2);
  const Anchor& a = pts[static_cast<std::size_t>(i)];
  const Anchor& b = pts[static_cast<std::size_t>(i) + 1];
  const double rate = (static_cast<double>(b.stamp_ns) - static_cast<double>(a.stamp_ns)) /
                      static_cast<double>(b.t_us - a.t_us);
  const double dt = static_cast<double>(t.count() - a.t_us);
  return static_cast<std::uint64_t>(static_cast<std::int64_t>(a.stamp_ns) +
                                    static_cast<std::int64_t>(std::llround(dt * rate)));
}

void TimeMap::reset() {
  anchors_.clear();
  newest_.reset();
}

}  // namespace evfuse
