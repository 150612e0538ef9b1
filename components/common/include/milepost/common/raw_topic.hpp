#pragma once
// Type-agnostic topics: a TopicDataType that keeps the serialized payload as bytes under the
// writer's type name (learned from discovery). Tools that handle every topic (topic echo/hz/bw,
// recorder, replayer) use it instead of per-type code. The bytes begin with the 4-byte
// encapsulation header (00 01 00 00 for little-endian XCDR1).
#include <fastdds/dds/topic/TopicDataType.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace milepost {

struct RawSample {
  std::vector<uint8_t> data;
};

class RawPubSubType : public eprosima::fastdds::dds::TopicDataType {
 public:
  explicit RawPubSubType(const std::string& type_name);

  bool serialize(void* data, eprosima::fastrtps::rtps::SerializedPayload_t* payload) override;
  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data) override;
  std::function<uint32_t()> getSerializedSizeProvider(void* data) override;
  void* createData() override;
  void deleteData(void* data) override;
  bool getKey(void* data, eprosima::fastrtps::rtps::InstanceHandle_t* handle,
              bool force_md5 = false) override;
};

}  // namespace milepost
