#pragma once
// One DDS participant per process, built from the project's Fast DDS XML profile.
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include <map>
#include <mutex>
#include <string>

namespace milepost {

// MILEPOST_DDS_PROFILE if set, else the profile installed with the sources (docker/).
std::string dds_profile_path();

// MILEPOST_DDS_PARTICIPANT if set, else "milepost_participant" (shared memory only; see the
// profile file for "milepost_participant_udp").
std::string dds_participant_profile();

class Participant {
 public:
  // Loads the XML profile (before any default QoS is read, or the profile is ignored) and creates
  // the participant on `domain_id`. `listener` (optional, not owned) sees discovery events.
  Participant(const std::string& name, int domain_id, const std::string& profile_file = "",
              eprosima::fastdds::dds::DomainParticipantListener* listener = nullptr);
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  eprosima::fastdds::dds::DomainParticipant* get() const { return participant_; }
  eprosima::fastdds::dds::Publisher* publisher() const { return publisher_; }
  eprosima::fastdds::dds::Subscriber* subscriber() const { return subscriber_; }
  int domain_id() const { return domain_id_; }
  const std::string& name() const { return name_; }

  // Registers `type` (once per type name) and returns the topic (created once per topic name).
  // Throws when the topic already exists with another type.
  eprosima::fastdds::dds::Topic* topic(const std::string& topic_name,
                                       eprosima::fastdds::dds::TypeSupport type);

 private:
  std::string name_;
  int domain_id_ = 0;
  eprosima::fastdds::dds::DomainParticipant* participant_ = nullptr;
  eprosima::fastdds::dds::Publisher* publisher_ = nullptr;
  eprosima::fastdds::dds::Subscriber* subscriber_ = nullptr;
  std::mutex mutex_;
  std::map<std::string, eprosima::fastdds::dds::Topic*> topics_;
};

}  // namespace milepost
