#pragma once
/// @file
/// @brief Typed DataReader that takes samples as loans (zero-copy for plain types), re-validates
/// each sample after use and counts the ones the writer overwrote meanwhile.

#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <fastdds/dds/core/LoanableSequence.hpp>
#include <fastdds/dds/core/status/BaseStatus.hpp>
#include <fastdds/dds/core/status/SubscriptionMatchedStatus.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>

#include "evfuse/core/time.hpp"
#include "evfuse/dds/participant.hpp"

namespace evfuse::dds {

/// @brief Counters of a Subscriber since its creation.
struct SubscriberStats {
  std::uint64_t received = 0;     ///< valid data samples handed to the application
  std::uint64_t overwritten = 0;  ///< samples found invalid after use (writer reused the slot)
  std::uint64_t lost = 0;         ///< samples the middleware reports lost (never delivered)
};

/// @brief Receives samples of the fastddsgen type `PubSubType::type` on one topic.
template <class PubSubType>
class Subscriber {
 public:
  using Msg = typename PubSubType::type;

  /// @brief Samples taken in one call, on loan until the batch is destroyed.
  class Batch {
   public:
    Batch(Batch&&) = delete;
    Batch(const Batch&) = delete;
    ~Batch() { reader_->return_loan(data_, infos_); }

    std::size_t size() const { return valid_.size(); }
    bool empty() const { return valid_.empty(); }
    /// @brief The i-th valid sample (zero-copy view into shared memory for plain types).
    const Msg& operator[](std::size_t i) const { return data_[valid_[i]]; }
    /// @brief Middleware metadata of the i-th sample.
    const eprosima::fastdds::dds::SampleInfo& info(std::size_t i) const {
      return infos_[valid_[i]];
    }
    /// @brief Call after using sample i: false if the writer overwrote it meanwhile, in which
    /// case whatever was computed from it must be discarded. Counts overwritten samples.
    bool still_valid(std::size_t i) {
      const std::int32_t k = valid_[i];
      if (reader_->is_sample_valid(&data_[k], &infos_[k])) return true;
      overwritten_->fetch_add(1, std::memory_order_relaxed);
      return false;
    }

   private:
    friend class Subscriber;
    Batch(eprosima::fastdds::dds::DataReader* r, std::atomic<std::uint64_t>* overwritten)
        : reader_(r), overwritten_(overwritten) {}
    eprosima::fastdds::dds::DataReader* reader_;
    std::atomic<std::uint64_t>* overwritten_;
    eprosima::fastdds::dds::LoanableSequence<Msg> data_;
    eprosima::fastdds::dds::SampleInfoSeq infos_;
    std::vector<std::int32_t> valid_;
  };

  /// @brief Creates the reader from `profile`; errors name the profile and topic.
  static Result<Subscriber> create(std::shared_ptr<Participant> participant,
                                   const std::string& topic_name, const std::string& profile) {
    namespace fdds = eprosima::fastdds::dds;
    auto topic = participant->topic(topic_name, fdds::TypeSupport(new PubSubType()));
    if (!topic) return topic.error();
    fdds::DataReaderQos qos;
    if (participant->subscriber()->get_datareader_qos_from_profile(profile, qos) !=
        ReturnCode_t::RETCODE_OK) {
      return Error{participant->profiles_file().string() + ": no data_reader profile '" + profile +
                   "'"};
    }
    fdds::DataReader* r = participant->subscriber()->create_datareader(*topic, qos);
    if (r == nullptr) {
      return Error{"cannot create DDS reader for '" + topic_name + "' with profile '" + profile +
                   "'"};
    }
    return Subscriber(std::move(participant), r);
  }

  Subscriber(Subscriber&&) noexcept = default;
  Subscriber& operator=(Subscriber&&) noexcept = default;
  ~Subscriber() = default;

  /// @brief Blocks until unread data arrives or `timeout` passes; true when data is waiting.
  bool wait(Nanoseconds timeout) {
    const auto s = std::chrono::duration_cast<std::chrono::seconds>(timeout);
    const auto ns = timeout - s;
    return state_->reader->wait_for_unread_message(eprosima::fastrtps::Duration_t(
        static_cast<std::int32_t>(s.count()), static_cast<std::uint32_t>(ns.count())));
  }

  /// @brief Takes up to `max_samples` samples on loan; only samples with valid data are exposed.
  std::unique_ptr<Batch> take(std::int32_t max_samples = 64) {
    std::unique_ptr<Batch> b(new Batch(state_->reader, &state_->overwritten));
    if (state_->reader->take(b->data_, b->infos_, max_samples) == ReturnCode_t::RETCODE_OK) {
      for (std::int32_t i = 0; i < static_cast<std::int32_t>(b->infos_.length()); ++i) {
        if (b->infos_[i].valid_data) b->valid_.push_back(i);
      }
      state_->received.fetch_add(b->valid_.size(), std::memory_order_relaxed);
    }
    return b;
  }

  /// @brief The underlying reader (for dds::WaitSet).
  eprosima::fastdds::dds::DataReader* raw() const { return state_->reader; }

  /// @brief Number of matched writers.
  int matched() const {
    eprosima::fastdds::dds::SubscriptionMatchedStatus st;
    state_->reader->get_subscription_matched_status(st);
    return st.current_count;
  }

  /// @brief Counters, including the middleware's sample-lost count.
  SubscriberStats stats() const {
    eprosima::fastdds::dds::SampleLostStatus lost;
    state_->reader->get_sample_lost_status(lost);
    return {state_->received.load(), state_->overwritten.load(),
            static_cast<std::uint64_t>(lost.total_count)};
  }

 private:
  struct State {
    State(std::shared_ptr<Participant> p, eprosima::fastdds::dds::DataReader* e)
        : participant(std::move(p)), reader(e) {}
    State(const State&) = delete;
    State& operator=(const State&) = delete;
    std::shared_ptr<Participant> participant;
    eprosima::fastdds::dds::DataReader* reader = nullptr;
    std::atomic<std::uint64_t> received{0};
    std::atomic<std::uint64_t> overwritten{0};
    ~State() {
      if (reader != nullptr) participant->subscriber()->delete_datareader(reader);
    }
  };

  Subscriber(std::shared_ptr<Participant> p, eprosima::fastdds::dds::DataReader* r)
      : state_(std::make_unique<State>(std::move(p), r)) {}

  std::unique_ptr<State> state_;
};

}  // namespace evfuse::dds
