#include "milepost/common/participant.hpp"

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastrtps/types/TypesBase.h>

#include <cstdlib>
#include <fstream>
#include <stdexcept>

#include "milepost/common/log.hpp"
#include "milepost/common/raw_topic.hpp"

namespace milepost {

namespace dds = eprosima::fastdds::dds;
using eprosima::fastrtps::types::ReturnCode_t;

std::string dds_profile_path() {
  if (const char* env = std::getenv("MILEPOST_DDS_PROFILE"); env != nullptr && *env != '\0') {
    return env;
  }
  return MILEPOST_DDS_PROFILE_DEFAULT;
}

std::string dds_participant_profile() {
  if (const char* env = std::getenv("MILEPOST_DDS_PARTICIPANT"); env != nullptr && *env != '\0') {
    return env;
  }
  return "milepost_participant";
}

namespace {
void load_profile_once(const std::string& path) {
  static std::mutex mutex;
  static std::string loaded;
  std::lock_guard<std::mutex> lock(mutex);
  if (loaded == path) return;
  if (!std::ifstream(path)) {
    throw std::runtime_error("DDS profile " + path + " cannot be read (set MILEPOST_DDS_PROFILE)");
  }
  if (dds::DomainParticipantFactory::get_instance()->load_XML_profiles_file(path) !=
      ReturnCode_t::RETCODE_OK) {
    throw std::runtime_error("DDS profile " + path + " is not a valid Fast DDS XML profile");
  }
  loaded = path;
}
}  // namespace

Participant::Participant(const std::string& name, int domain_id, const std::string& profile_file,
                         dds::DomainParticipantListener* listener)
    : name_(name), domain_id_(domain_id) {
  auto* factory = dds::DomainParticipantFactory::get_instance();
  load_profile_once(profile_file.empty() ? dds_profile_path() : profile_file);
  dds::DomainParticipantQos qos;
  const std::string profile = dds_participant_profile();
  if (factory->get_participant_qos_from_profile(profile, qos) != ReturnCode_t::RETCODE_OK) {
    throw std::runtime_error("the DDS profile file has no participant profile '" + profile +
                             "' (MILEPOST_DDS_PARTICIPANT)");
  }
  qos.name(name);
  participant_ = factory->create_participant(domain_id, qos, listener, dds::StatusMask::none());
  if (participant_ == nullptr) {
    throw std::runtime_error("cannot create a DDS participant on domain " + std::to_string(domain_id));
  }
  publisher_ = participant_->create_publisher(participant_->get_default_publisher_qos());
  subscriber_ = participant_->create_subscriber(participant_->get_default_subscriber_qos());
  if (publisher_ == nullptr || subscriber_ == nullptr) {
    throw std::runtime_error("cannot create the DDS publisher/subscriber");
  }
  LOG_DEBUG << "participant '" << name << "' on domain " << domain_id;
}

Participant::~Participant() {
  if (participant_ == nullptr) return;
  participant_->delete_contained_entities();
  dds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
}

dds::Topic* Participant::topic(const std::string& topic_name, dds::TypeSupport type) {
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = topics_.find(topic_name);
  if (it != topics_.end()) {
    if (it->second->get_type_name() != type.get_type_name()) {
      throw std::runtime_error("topic " + topic_name + " already has type " +
                               it->second->get_type_name() + ", not " + type.get_type_name());
    }
    return it->second;
  }
  const dds::TypeSupport known = participant_->find_type(type.get_type_name());
  if (!known.empty() && known.get() != type.get() &&
      (dynamic_cast<RawPubSubType*>(known.get()) != nullptr) !=
          (dynamic_cast<RawPubSubType*>(type.get()) != nullptr)) {
    // One type name has one type support per participant: generated code must come first.
    throw std::runtime_error("type " + type.get_type_name() +
                             " is already used as raw bytes in this participant; create its typed "
                             "endpoints before its raw ones");
  }
  if (known.empty()) {
    if (type.register_type(participant_) != ReturnCode_t::RETCODE_OK) {
      throw std::runtime_error("cannot register type " + type.get_type_name());
    }
  }
  dds::Topic* t = participant_->create_topic(topic_name, type.get_type_name(),
                                             participant_->get_default_topic_qos());
  if (t == nullptr) throw std::runtime_error("cannot create topic " + topic_name);
  topics_[topic_name] = t;
  return t;
}

}  // namespace milepost
