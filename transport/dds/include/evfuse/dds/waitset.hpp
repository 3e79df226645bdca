#pragma once
/// @file
/// @brief Waits on several subscribers at once (a Fast DDS WaitSet with one ReadCondition per
/// reader) plus a guard condition that another thread triggers to wake the waiter (stop).
///
/// @code
///   dds::WaitSet ws;
///   const auto packets = ws.attach(packets_sub), images = ws.attach(images_sub);
///   auto listener = stop.add_listener([&ws] { ws.wake(); });
///   while (!stopped) {
///     const dds::Ready ready = ws.wait(std::chrono::milliseconds(100));
///     if (ready.has(packets)) ...
///   }
/// @endcode
/// Destroy the WaitSet before the subscribers it watches.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include <fastdds/dds/core/condition/GuardCondition.hpp>
#include <fastdds/dds/core/condition/WaitSet.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/ReadCondition.hpp>

#include "evfuse/core/result.hpp"
#include "evfuse/core/time.hpp"

namespace evfuse::dds {

/// @brief Which attached readers have samples waiting after a wait().
struct Ready {
  std::uint64_t mask = 0;  ///< bit i: the reader attached i-th
  bool woken = false;      ///< wake() was called (the guard condition fired)
  /// @brief True when reader `index` has samples.
  bool has(std::size_t index) const { return (mask >> index) & 1U; }
  /// @brief True when no reader has samples.
  bool none() const { return mask == 0; }
};

/// @brief One waiter over up to 64 readers.
class WaitSet {
 public:
  WaitSet();
  ~WaitSet();
  WaitSet(const WaitSet&) = delete;
  WaitSet& operator=(const WaitSet&) = delete;

  /// @brief Watches a subscriber (any dds::Subscriber<T>); returns its index for Ready::has().
  template <class Sub>
  std::size_t attach(Sub& subscriber) {
    return attach_reader(subscriber.raw());
  }
  /// @brief Watches a raw reader; throws std::runtime_error when Fast DDS refuses.
  std::size_t attach_reader(eprosima::fastdds::dds::DataReader* reader);

  /// @brief Blocks until a watched reader holds samples, wake() is called, or `timeout` passes.
  Ready wait(Nanoseconds timeout);
  /// @brief Wakes a current or the next wait() (thread-safe; call from a signal thread).
  void wake();

 private:
  struct Watched {
    eprosima::fastdds::dds::DataReader* reader;
    eprosima::fastdds::dds::ReadCondition* condition;
  };
  eprosima::fastdds::dds::WaitSet waitset_;
  eprosima::fastdds::dds::GuardCondition guard_;
  std::vector<Watched> watched_;
};

}  // namespace evfuse::dds
