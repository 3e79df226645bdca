#pragma once
/// @file
/// @brief A Fast DDS domain participant created from an XML profile, owning its publisher,
/// subscriber and topics. Publishers and Subscribers keep it alive (shared ownership).

#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include "evfuse/core/result.hpp"
#include "evfuse/dds/shm_cleanup.hpp"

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

/// @brief What a process will take from its (loaded) profiles file.
struct ProfileNeeds {
  std::vector<std::string> writers;  ///< data_writer profiles
  std::vector<std::string> readers;  ///< data_reader profiles
};

/// @brief Whether the loaded profile files define participant profile `name`.
Status check_participant_profile(const std::filesystem::path& file, const std::string& name);

/// @brief Whether the loaded profile files define every profile of `needs`; the error names the
/// first missing one. Creates nothing.
Status check_endpoint_profiles(const std::filesystem::path& file, const ProfileNeeds& needs);

/// @brief Mode of this process's Fast DDS files in /dev/shm: owner and group (the evfuse
/// user's group, see deploy/systemd), never others.
constexpr mode_t kSharedMemoryMode = 0660;

/// @brief Applies kSharedMemoryMode to the shared-memory files this process created so far.
void harden_shared_memory();

/// @brief One DomainParticipant with a default Publisher and Subscriber.
class Participant {
 public:
  /// @brief Loads the profiles and creates the participant; errors name the file and profile.
  /// The participant holds an OwnerLock for its data-sharing segments while it lives.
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
  /// @brief The participant's GUID prefix as 24 hex digits (as in data-sharing segment names).
  std::string guid_prefix_hex() const;

 private:
  explicit Participant(ParticipantOptions options) : options_(std::move(options)) {}

  ParticipantOptions options_;
  eprosima::fastdds::dds::DomainParticipant* participant_ = nullptr;
  eprosima::fastdds::dds::Publisher* publisher_ = nullptr;
  eprosima::fastdds::dds::Subscriber* subscriber_ = nullptr;
  std::mutex mutex_;
  std::map<std::string, eprosima::fastdds::dds::Topic*> topics_;
  std::optional<OwnerLock> owner_;  // released after the participant (and its segments) are gone
};

}  // namespace evfuse::dds
