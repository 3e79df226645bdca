#include "evfuse/core/time.hpp"

#include <ctime>

namespace evfuse {

CommonClock::time_point CommonClock::now() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return time_point{Nanoseconds{static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec}};
}

}  // namespace evfuse
