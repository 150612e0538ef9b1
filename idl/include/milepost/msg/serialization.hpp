#pragma once
// A message of our IDL to and from its serialized payload, exactly as Fast DDS writes it on the
// wire and the recorder keeps it (XCDR1, 4-byte encapsulation header included).
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include <milepost/msg/types.hpp>

namespace milepost::msg {

template <typename T>
std::vector<uint8_t> serialize(const T& message) {
  typename TypeSupport<T>::PubSubType type;
  T& m = const_cast<T&>(message);  // the generated interface takes void*; it only reads
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.getSerializedSizeProvider(&m)());
  if (!type.serialize(&m, &payload)) {
    throw std::runtime_error(std::string("cannot serialize a ") + TypeSupport<T>::name);
  }
  return std::vector<uint8_t>(payload.data, payload.data + payload.length);
}

// Throws std::runtime_error naming `what` when the bytes are not a T.
template <typename T>
void deserialize(const std::vector<uint8_t>& data, T& out, const std::string& what) {
  typename TypeSupport<T>::PubSubType type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<uint32_t>(data.size()));
  std::memcpy(payload.data, data.data(), data.size());
  payload.length = static_cast<uint32_t>(data.size());
  if (!type.deserialize(&payload, &out)) throw std::runtime_error("cannot decode " + what);
}

}  // namespace milepost::msg
