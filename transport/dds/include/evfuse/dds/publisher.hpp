#pragma once
/// @file
/// @brief Typed DataWriter with zero-copy loans. QoS comes from an XML data_writer profile.

#include <atomic>
#include <chrono>
#include <cstdint>
#include <exception>
#include <memory>
#include <optional>
#include <string>

#include <fastdds/dds/core/status/PublicationMatchedStatus.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>

#include "evfuse/core/time.hpp"
#include "evfuse/dds/participant.hpp"

namespace evfuse::dds {

/// @brief Publishes samples of the fastddsgen type `PubSubType::type` on one topic.
/// @brief Before a writer with matched readers is deleted: waits (up to 1 s) for reliable readers
/// to acknowledge, then 200 ms more. Fast DDS 2.9.1 unmaps a deleted data-sharing writer's pool in
/// the readers at once, even under samples they still hold on loan.
void drain(eprosima::fastdds::dds::DataWriter* writer);

template <class PubSubType>
class Publisher {
 public:
  using Msg = typename PubSubType::type;

  /// @brief A loaned sample in the writer's shared pool; discarded unless published.
  class Loan {
   public:
    Loan(Loan&& o) noexcept : writer_(o.writer_), sample_(o.sample_) { o.sample_ = nullptr; }
    Loan(const Loan&) = delete;
    Loan& operator=(const Loan&) = delete;
    Loan& operator=(Loan&&) = delete;
    ~Loan() {
      if (sample_ != nullptr) {
        void* p = sample_;
        writer_->discard_loan(p);
      }
    }
    Msg& operator*() const { return *sample_; }
    Msg* operator->() const { return sample_; }

   private:
    friend class Publisher;
    Loan(eprosima::fastdds::dds::DataWriter* w, Msg* s) : writer_(w), sample_(s) {}
    eprosima::fastdds::dds::DataWriter* writer_;
    Msg* sample_;
  };

  /// @brief Creates the writer from `profile`; errors name the profile and topic.
  static Result<Publisher> create(std::shared_ptr<Participant> participant,
                                  const std::string& topic_name, const std::string& profile) {
    namespace fdds = eprosima::fastdds::dds;
    auto topic = participant->topic(topic_name, fdds::TypeSupport(new PubSubType()));
    if (!topic) return topic.error();
    fdds::DataWriterQos qos;
    if (participant->publisher()->get_datawriter_qos_from_profile(profile, qos) !=
        ReturnCode_t::RETCODE_OK) {
      return Error{participant->profiles_file().string() + ": no data_writer profile '" + profile +
                   "'"};
    }
    fdds::DataWriter* w = participant->publisher()->create_datawriter(*topic, qos);
    if (w == nullptr) {
      return Error{"cannot create DDS writer for '" + topic_name + "' with profile '" + profile +
                   "'"};
    }
    harden_shared_memory();  // the writer's data-sharing pool
    return Publisher(std::move(participant), w, *topic, qos);
  }

  Publisher(Publisher&&) noexcept = default;
  Publisher& operator=(Publisher&&) noexcept = default;
  ~Publisher() = default;

  /// @brief Borrows a sample from the writer's pool (no initialisation); nullopt when the pool is
  /// exhausted or the type is not plain (counted in loan_failures()). With recreate_after() set,
  /// a failed loan after that long of failed loans replaces the writer (recreate()) first.
  std::optional<Loan> loan() {
    void* sample = nullptr;
    if (state_->writer->loan_sample(sample) != ReturnCode_t::RETCODE_OK) {
      state_->loan_failures.fetch_add(1, std::memory_order_relaxed);
      recreate_if_lost();
      return std::nullopt;
    }
    state_->failing_since.reset();
    return Loan(state_->writer, static_cast<Msg*>(sample));
  }

  /// @brief Loans failing for `after` (0 = never, the default) mean the pool is lost: the next
  /// failed loan calls recreate(). Only for publishers whose loans never outlive the next loan().
  void recreate_after(Nanoseconds after) { state_->recreate_after = after; }

  /// @brief Replaces the DataWriter by a new one with the same topic and QoS (a fresh pool); the
  /// old one is drained (see drain()) and deleted. Fast DDS 2.9.1 loses a pool slot with some of
  /// the writes it aborts (write_faults()); once the losses eat the pool, no loan succeeds again
  /// and only a new writer brings the stream back. Call it with no Loan of this publisher alive.
  /// False (the old writer kept) if the new writer cannot be created.
  bool recreate() {
    namespace fdds = eprosima::fastdds::dds;
    fdds::DataWriter* fresh =
        state_->participant->publisher()->create_datawriter(state_->topic, state_->qos);
    if (fresh == nullptr) return false;
    harden_shared_memory();
    fdds::DataWriter* old = state_->writer;
    state_->writer = fresh;
    State::retire(*state_->participant, old);
    state_->recreations.fetch_add(1, std::memory_order_relaxed);
    return true;
  }

  /// @brief Publishes a loaned sample; the loan is consumed whether or not the write succeeds.
  /// Never throws: Fast DDS 2.9.1 throws boost::interprocess_exception from a write when a
  /// data-sharing reader stalls holding its notification mutex (e.g. a SIGSTOPped consumer);
  /// that write counts as failed (write_failures(), write_faults()) and the writer goes on.
  bool publish(Loan&& loan) {
    Msg* s = loan.sample_;
    loan.sample_ = nullptr;
    try {
      if (state_->writer->write(s)) return true;
    } catch (const std::exception&) {
      // The sample already left the loan list for the history (the throw comes from delivery).
      count_fault();
      return false;
    }
    void* p = s;
    state_->writer->discard_loan(p);
    state_->write_failures.fetch_add(1, std::memory_order_relaxed);
    return false;
  }

  /// @brief Publishes a copy of `msg` (for non-plain types such as health); never throws.
  bool write(const Msg& msg) {
    try {
      if (state_->writer->write(const_cast<Msg*>(&msg))) return true;
    } catch (const std::exception&) {
      count_fault();
      return false;
    }
    state_->write_failures.fetch_add(1, std::memory_order_relaxed);
    return false;
  }

  /// @brief Number of matched readers.
  int matched() const {
    eprosima::fastdds::dds::PublicationMatchedStatus st;
    state_->writer->get_publication_matched_status(st);
    return st.current_count;
  }

  std::uint64_t loan_failures() const { return state_->loan_failures.load(); }
  /// @brief Times recreate() replaced the writer, and times a new writer could not be created.
  std::uint64_t recreations() const { return state_->recreations.load(); }
  std::uint64_t recreate_failures() const { return state_->recreate_failures.load(); }
  std::uint64_t write_failures() const { return state_->write_failures.load(); }
  /// @brief Writes that Fast DDS aborted with an exception (a stalled data-sharing reader).
  std::uint64_t write_faults() const { return state_->write_faults.load(); }

 private:
  struct State {
    State(std::shared_ptr<Participant> p, eprosima::fastdds::dds::DataWriter* e,
          eprosima::fastdds::dds::Topic* t, const eprosima::fastdds::dds::DataWriterQos& q)
        : participant(std::move(p)), writer(e), topic(t), qos(q) {}
    State(const State&) = delete;
    State& operator=(const State&) = delete;
    std::shared_ptr<Participant> participant;
    eprosima::fastdds::dds::DataWriter* writer = nullptr;
    eprosima::fastdds::dds::Topic* topic = nullptr;
    eprosima::fastdds::dds::DataWriterQos qos;
    std::atomic<std::uint64_t> recreations{0}, recreate_failures{0};
    Nanoseconds recreate_after{0};
    std::optional<std::chrono::steady_clock::time_point> failing_since;
    std::atomic<std::uint64_t> loan_failures{0};
    std::atomic<std::uint64_t> write_failures{0};
    std::atomic<std::uint64_t> write_faults{0};
    ~State() {
      if (writer != nullptr) retire(*participant, writer);
    }
    static void retire(Participant& p, eprosima::fastdds::dds::DataWriter* w) {
      try {
        drain(w);
        p.publisher()->delete_datawriter(w);
      } catch (const std::exception&) {
        // A stalled reader's lock timed out while the writer said goodbye: it is gone anyway.
      }
    }
  };

  void recreate_if_lost() {
    if (state_->recreate_after.count() == 0) return;
    const auto now = std::chrono::steady_clock::now();
    if (!state_->failing_since) state_->failing_since = now;
    if (now - *state_->failing_since < state_->recreate_after) return;
    state_->failing_since.reset();
    if (!recreate()) state_->recreate_failures.fetch_add(1, std::memory_order_relaxed);
  }

  void count_fault() {
    state_->write_failures.fetch_add(1, std::memory_order_relaxed);
    state_->write_faults.fetch_add(1, std::memory_order_relaxed);
  }

  Publisher(std::shared_ptr<Participant> p, eprosima::fastdds::dds::DataWriter* w,
            eprosima::fastdds::dds::Topic* t, const eprosima::fastdds::dds::DataWriterQos& q)
      : state_(std::make_unique<State>(std::move(p), w, t, q)) {}

  std::unique_ptr<State> state_;
};

}  // namespace evfuse::dds
