#include "evfuse/events/spatiotemporal_filter.hpp"

#include <algorithm>

#include "evfuse/events/filter.hpp"
#include "params_util.hpp"

namespace evfuse::events {

config::Issues SpatiotemporalFilter::Params::validate() const {
  config::Issues issues;
  detail::require_sensor(issues, "spatiotemporal.sensor", sensor);
  config::require_range(issues, "spatiotemporal.radius_x", radius_x, 0, 32);
  config::require_range(issues, "spatiotemporal.radius_y", radius_y, 0, 32);
  config::require_positive(issues, "spatiotemporal.window_s", detail::to_seconds(window));
  config::require_range(issues, "spatiotemporal.min_events", min_events, 1, 1'000'000);
  return issues;
}

SpatiotemporalFilter::SpatiotemporalFilter(const Params& params) : params_(params) {
  detail::throw_if_invalid(params_.validate());
  stride_ = static_cast<std::size_t>(params_.sensor.width) +
            2 * static_cast<std::size_t>(params_.radius_x);
  const std::size_t rows = static_cast<std::size_t>(params_.sensor.height) +
                           2 * static_cast<std::size_t>(params_.radius_y);
  counts_.assign(stride_ * rows, 0);
  fifo_.resize(1024);
}

void SpatiotemporalFilter::reset() {
  std::fill(counts_.begin(), counts_.end(), 0U);
  head_ = 0;
  size_ = 0;
}

void SpatiotemporalFilter::grow_fifo() {
  std::vector<Entry> bigger(fifo_.size() * 2);
  const std::size_t mask = fifo_.size() - 1;
  for (std::size_t i = 0; i < size_; ++i) bigger[i] = fifo_[(head_ + i) & mask];
  fifo_.swap(bigger);
  head_ = 0;
}

std::size_t SpatiotemporalFilter::process(std::span<const Event> in, std::vector<Event>& out) {
  const std::size_t before = out.size();
  const SensorSize sensor = params_.sensor;
  const std::size_t rx = static_cast<std::size_t>(params_.radius_x);
  const std::size_t ry = static_cast<std::size_t>(params_.radius_y);
  const std::size_t column = 2 * ry + 1;
  const std::size_t row = 2 * rx + 1;
  const std::size_t stride = stride_;
  const std::int64_t window = params_.window.count();
  const auto min_events = static_cast<std::uint32_t>(params_.min_events);
  std::uint32_t* const counts = counts_.data();

  for (const Event& e : in) {
    if (!on_sensor(e, sensor)) continue;
    const std::int64_t t = e.t.count();

    // Expire events older than t - window (the lower bound is inclusive, so t_j == t - window
    // stays counted).
    const std::int64_t oldest = t - window;
    std::size_t mask = fifo_.size() - 1;
    while (size_ != 0 && fifo_[head_].t < oldest) {
      std::uint32_t* c = counts + (fifo_[head_].cell - ry * stride);
      for (std::size_t k = 0; k < column; ++k, c += stride) --*c;
      head_ = (head_ + 1) & mask;
      --size_;
    }

    // Count this event into the vertical strips of its column.
    const std::size_t cell = (e.y + ry) * stride + (e.x + rx);
    std::uint32_t* c = counts + (cell - ry * stride);
    for (std::size_t k = 0; k < column; ++k, c += stride) ++*c;
    if (size_ == fifo_.size()) {
      grow_fifo();
      mask = fifo_.size() - 1;
    }
    fifo_[(head_ + size_) & mask] = Entry{t, static_cast<std::uint32_t>(cell)};
    ++size_;

    // Neighbourhood count: sum of the 2 rx + 1 strips centred on x.
    const std::uint32_t* r = counts + (cell - rx);
    std::uint32_t n = 0;
    for (std::size_t k = 0; k < row; ++k) n += r[k];
    if (n >= min_events) out.push_back(e);
  }
  return out.size() - before;
}

}  // namespace evfuse::events
