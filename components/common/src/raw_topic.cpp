#include "milepost/common/raw_topic.hpp"

#include <cstring>

namespace milepost {

using eprosima::fastrtps::rtps::InstanceHandle_t;
using eprosima::fastrtps::rtps::SerializedPayload_t;

RawPubSubType::RawPubSubType(const std::string& type_name) {
  setName(type_name.c_str());
  // Initial payload size; payloads grow as needed (PREALLOCATED_WITH_REALLOC).
  m_typeSize = 64 * 1024;
  m_isGetKeyDefined = false;
}

bool RawPubSubType::serialize(void* data, SerializedPayload_t* payload) {
  const auto& sample = *static_cast<RawSample*>(data);
  if (sample.data.size() < 4 || payload->max_size < sample.data.size()) return false;
  std::memcpy(payload->data, sample.data.data(), sample.data.size());
  payload->length = static_cast<uint32_t>(sample.data.size());
  payload->encapsulation = sample.data[1] == 0 ? 0 : 1;  // CDR_BE : CDR_LE
  return true;
}

bool RawPubSubType::deserialize(SerializedPayload_t* payload, void* data) {
  auto& sample = *static_cast<RawSample*>(data);
  sample.data.assign(payload->data, payload->data + payload->length);
  return true;
}

std::function<uint32_t()> RawPubSubType::getSerializedSizeProvider(void* data) {
  return [data]() { return static_cast<uint32_t>(static_cast<RawSample*>(data)->data.size()); };
}

void* RawPubSubType::createData() { return new RawSample(); }
void RawPubSubType::deleteData(void* data) { delete static_cast<RawSample*>(data); }

bool RawPubSubType::getKey(void*, InstanceHandle_t*, bool) { return false; }

}  // namespace milepost
