#include "evfuse/dds/participant.hpp"

#include <cstdio>
#include <set>
#include <thread>

#include <fastdds/dds/core/status/PublicationMatchedStatus.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>

#include <fastrtps/xmlparser/XMLProfileManager.h>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>

namespace evfuse::dds {

namespace fdds = eprosima::fastdds::dds;

Status load_profiles(const std::filesystem::path& file) {
  static std::mutex mutex;
  static std::set<std::string> loaded;
  std::lock_guard lock(mutex);
  const std::string key = std::filesystem::absolute(file).lexically_normal().string();
  if (loaded.count(key)) return {};
  if (!std::filesystem::is_regular_file(file)) {
    return Error{file.string() + ": DDS profile file not found (or not a regular file)"};
  }
  if (fdds::DomainParticipantFactory::get_instance()->load_XML_profiles_file(key) !=
      ReturnCode_t::RETCODE_OK) {
    return Error{file.string() + ": Fast DDS rejected the XML profile file"};
  }
  loaded.insert(key);
  return {};
}

Status check_participant_profile(const std::filesystem::path& file, const std::string& name) {
  fdds::DomainParticipantQos qos;
  if (fdds::DomainParticipantFactory::get_instance()->get_participant_qos_from_profile(name, qos) !=
      ReturnCode_t::RETCODE_OK) {
    return Error{file.string() + ": no participant profile '" + name + "'"};
  }
  return {};
}

Status check_endpoint_profiles(const std::filesystem::path& file, const ProfileNeeds& needs) {
  namespace xml = eprosima::fastrtps::xmlparser;
  for (const auto& w : needs.writers) {
    eprosima::fastrtps::PublisherAttributes a;
    if (xml::XMLProfileManager::fillPublisherAttributes(w, a, false) != xml::XMLP_ret::XML_OK) {
      return Error{file.string() + ": no data_writer profile '" + w + "'"};
    }
  }
  for (const auto& r : needs.readers) {
    eprosima::fastrtps::SubscriberAttributes a;
    if (xml::XMLProfileManager::fillSubscriberAttributes(r, a, false) != xml::XMLP_ret::XML_OK) {
      return Error{file.string() + ": no data_reader profile '" + r + "'"};
    }
  }
  return {};
}

void drain(fdds::DataWriter* writer) {
  fdds::PublicationMatchedStatus st;
  writer->get_publication_matched_status(st);
  if (st.current_count == 0) return;
  writer->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(1, 0));
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
}

Result<std::shared_ptr<Participant>> Participant::create(const ParticipantOptions& options) {
  if (Status s = load_profiles(options.profiles_file); !s) return s.error();
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  fdds::DomainParticipantQos qos;
  if (factory->get_participant_qos_from_profile(options.profile, qos) != ReturnCode_t::RETCODE_OK) {
    return Error{options.profiles_file.string() + ": no participant profile '" + options.profile +
                 "'"};
  }
  qos.name(options.name);
  std::shared_ptr<Participant> p(new Participant(options));
  p->participant_ =
      factory->create_participant(static_cast<fdds::DomainId_t>(options.domain_id), qos);
  if (p->participant_ == nullptr) {
    return Error{"cannot create DDS participant with profile '" + options.profile + "'"};
  }
  auto owner = OwnerLock::acquire(p->guid_prefix_hex());
  if (!owner) return owner.error();
  p->owner_.emplace(std::move(owner.value()));
  harden_shared_memory();
  p->publisher_ = p->participant_->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  p->subscriber_ = p->participant_->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
  if (p->publisher_ == nullptr || p->subscriber_ == nullptr) {
    return Error{"cannot create DDS publisher/subscriber for profile '" + options.profile + "'"};
  }
  return p;
}

void harden_shared_memory() { restrict_own_shared_memory(kSharedMemoryMode); }

std::string Participant::guid_prefix_hex() const {
  return dds::guid_prefix_hex(participant_->guid().guidPrefix.value);
}

Participant::~Participant() {
  if (participant_ == nullptr) return;
  participant_->delete_contained_entities();
  fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
}

Result<fdds::Topic*> Participant::topic(const std::string& name, const fdds::TypeSupport& type) {
  std::lock_guard lock(mutex_);
  if (auto it = topics_.find(name); it != topics_.end()) return it->second;
  if (type.register_type(participant_) != ReturnCode_t::RETCODE_OK) {
    return Error{"cannot register DDS type '" + type.get_type_name() + "'"};
  }
  fdds::Topic* t = participant_->create_topic(name, type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
  if (t == nullptr) return Error{"cannot create DDS topic '" + name + "'"};
  topics_[name] = t;
  return t;
}

}  // namespace evfuse::dds
