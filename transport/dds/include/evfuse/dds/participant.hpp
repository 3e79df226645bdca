#pragma once
/// @file
/// @brief A Fast DDS domain participant created from an XML profile, owning its publisher,
/// subscriber and topics. Publishers and Subscribers keep it alive (shared ownership).

#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <string>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include "evfuse/core/result.hpp"

namespace evfuse::dds {

/// @brief Where a participant's QoS comes from.
struct ParticipantOptions {
  int domain_id = 0;
  std::filesystem::path profiles_file;  ///< Fast DDS XML profiles (deploy/dds/evfuse_profiles.xml)
  std::string profile;                  ///< participant profile name in that file
  std::string name;                     ///< participant name seen by discovery tools
};

/// @brief Loads an XML profile file once per process.
Status load_profiles(const std::filesystem::path& file);

/// @brief One DomainParticipant with a default Publisher and Subscriber.
class Participant {
 public:
  /// @brief Loads the profiles and creates the participant; errors name the file and profile.
  static Result<std::shared_ptr<Participant>> create(const ParticipantOptions& options);
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  /// @brief Finds or creates a topic of the given type (registering the type once).
  Result<eprosima::fastdds::dds::Topic*> topic(const std::string& name,
                                               const eprosima::fastdds::dds::TypeSupport& type);

  eprosima::fastdds::dds::DomainParticipant* raw() const { return participant_; }
  eprosima::fastdds::dds::Publisher* publisher() const { return publisher_; }
  eprosima::fastdds::dds::Subscriber* subscriber() const { return subscriber_; }
  const std::filesystem::path& profiles_file() const { return options_.profiles_file; }

 private:
  explicit Participant(ParticipantOptions options) : options_(std::move(options)) {}

  ParticipantOptions options_;
  eprosima::fastdds::dds::DomainParticipant* participant_ = nullptr;
  eprosima::fastdds::dds::Publisher* publisher_ = nullptr;
  eprosima::fastdds::dds::Subscriber* subscriber_ = nullptr;
  std::mutex mutex_;
  std::map<std::string, eprosima::fastdds::dds::Topic*> topics_;
};

}  // namespace evfuse::dds
