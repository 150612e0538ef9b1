#pragma once
// A message of our IDL to and from its serialized payload, exactly as Fast DDS writes it on the
// wire and the recorder keeps it (XCDR1, 4-byte encapsulation header included). Fast CDR only:
// the same steps as the fastddsgen PubSubType's serialize and deserialize, without DDS (a test
// checks the bytes against the PubSubType's).
#include <fastcdr/Cdr.h>
#include <fastcdr/FastBuffer.h>
#include <fastcdr/exceptions/NotEnoughMemoryException.h>

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include <milepost/msg/types.hpp>

namespace milepost::msg {

template <typename T>
std::vector<uint8_t> serialize(const T& message) {
  // Zero-filled, as Fast DDS's payload: alignment padding is skipped over, not written.
  std::vector<uint8_t> bytes(T::getCdrSerializedSize(message) + 4u, 0);
  eprosima::fastcdr::FastBuffer buffer(reinterpret_cast<char*>(bytes.data()), bytes.size());
  eprosima::fastcdr::Cdr cdr(buffer, eprosima::fastcdr::Cdr::DEFAULT_ENDIAN,
                             eprosima::fastcdr::Cdr::DDS_CDR);
  try {
    cdr.serialize_encapsulation();
    message.serialize(cdr);
  } catch (const eprosima::fastcdr::exception::NotEnoughMemoryException&) {
    throw std::runtime_error(std::string("cannot serialize a ") + TypeSupport<T>::name);
  }
  bytes.resize(cdr.getSerializedDataLength());
  return bytes;
}

// Throws std::runtime_error naming `what` when the bytes are not a T.
template <typename T>
void deserialize(const std::vector<uint8_t>& data, T& out, const std::string& what) {
  // Deserialization only reads the buffer.
  eprosima::fastcdr::FastBuffer buffer(
      const_cast<char*>(reinterpret_cast<const char*>(data.data())), data.size());
  eprosima::fastcdr::Cdr cdr(buffer, eprosima::fastcdr::Cdr::DEFAULT_ENDIAN,
                             eprosima::fastcdr::Cdr::DDS_CDR);
  try {
    cdr.read_encapsulation();
    out.deserialize(cdr);
  } catch (const eprosima::fastcdr::exception::NotEnoughMemoryException&) {
    throw std::runtime_error("cannot decode " + what);
  }
}

}  // namespace milepost::msg
