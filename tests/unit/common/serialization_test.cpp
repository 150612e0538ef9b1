// msg::serialize and msg::deserialize (Fast CDR only) against the fastddsgen PubSubType that a
// DDS writer and reader use: the same bytes, both ways, for every contract type.
#include <gtest/gtest.h>

#include <fastdds/rtps/common/SerializedPayload.h>

#include <cstring>
#include <vector>

#include <milepost/msg/pubsub_types.hpp>
#include <milepost/msg/serialization.hpp>

#include "sample_messages.hpp"

namespace milepost {
namespace {

template <typename T>
std::vector<uint8_t> pubsub_serialize(const T& message) {
  typename msg::DdsTypeSupport<T>::PubSubType type;
  T& m = const_cast<T&>(message);  // the generated interface takes void*; it only reads
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.getSerializedSizeProvider(&m)());
  EXPECT_TRUE(type.serialize(&m, &payload));
  return std::vector<uint8_t>(payload.data, payload.data + payload.length);
}

template <typename T>
T pubsub_deserialize(const std::vector<uint8_t>& bytes) {
  typename msg::DdsTypeSupport<T>::PubSubType type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<uint32_t>(bytes.size()));
  std::memcpy(payload.data, bytes.data(), bytes.size());
  payload.length = static_cast<uint32_t>(bytes.size());
  T out;
  EXPECT_TRUE(type.deserialize(&payload, &out));
  return out;
}

template <typename T>
void expect_same_as_pubsub(uint64_t seq) {
  SCOPED_TRACE(msg::TypeSupport<T>::name);
  const T message = testing::sample_of<T>(seq, 37);
  const std::vector<uint8_t> ours = msg::serialize(message);
  ASSERT_EQ(ours, pubsub_serialize(message));
  EXPECT_TRUE(pubsub_deserialize<T>(ours) == message);
  T back;
  msg::deserialize(ours, back, "sample");
  EXPECT_TRUE(back == message);
}

TEST(Serialization, EveryContractTypeHasThePubSubTypesBytesBothWays) {
  for (uint64_t seq : {0u, 1u, 7u}) {
    expect_same_as_pubsub<msg::PointCloud>(seq);
    expect_same_as_pubsub<msg::Imu>(seq);
    expect_same_as_pubsub<msg::GnssFix>(seq);
    expect_same_as_pubsub<msg::VehicleCommand>(seq);
    expect_same_as_pubsub<msg::LidarPose>(seq);
    expect_same_as_pubsub<msg::Pva>(seq);
    expect_same_as_pubsub<msg::LocalizationOutput>(seq);
    expect_same_as_pubsub<msg::GroundTruth>(seq);
    expect_same_as_pubsub<msg::Diagnostics>(seq);
  }
}

TEST(Serialization, ATruncatedPayloadIsAnErrorNamingWhatWasDecoded) {
  std::vector<uint8_t> bytes = msg::serialize(testing::sample_of<msg::LidarPose>(3));
  bytes.resize(bytes.size() / 2);
  msg::LidarPose out;
  try {
    msg::deserialize(bytes, out, "the third pose");
    FAIL() << "a truncated payload decoded";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("cannot decode the third pose"), std::string::npos);
  }
}

}  // namespace
}  // namespace milepost
