#include "milepost/common/dds_qos.hpp"

#include <gtest/gtest.h>

#include "milepost/common/topics.hpp"

namespace milepost {
namespace {

namespace dds = eprosima::fastdds::dds;

TEST(Qos, SensorIsBestEffortVolatileDepth5) {
  const auto w = writer_qos(QosPreset::Sensor, dds::DataWriterQos());
  EXPECT_EQ(w.reliability().kind, dds::BEST_EFFORT_RELIABILITY_QOS);
  EXPECT_EQ(w.durability().kind, dds::VOLATILE_DURABILITY_QOS);
  EXPECT_EQ(w.history().kind, dds::KEEP_LAST_HISTORY_QOS);
  EXPECT_EQ(w.history().depth, 5);
}

TEST(Qos, StateIsReliableVolatileDepth10) {
  const auto r = reader_qos(QosPreset::State, dds::DataReaderQos());
  EXPECT_EQ(r.reliability().kind, dds::RELIABLE_RELIABILITY_QOS);
  EXPECT_EQ(r.durability().kind, dds::VOLATILE_DURABILITY_QOS);
  EXPECT_EQ(r.history().depth, 10);
}

TEST(Qos, LatchedIsReliableTransientLocal) {
  const auto w = writer_qos(QosPreset::Latched, dds::DataWriterQos());
  const auto r = reader_qos(QosPreset::Latched, dds::DataReaderQos());
  EXPECT_EQ(w.reliability().kind, dds::RELIABLE_RELIABILITY_QOS);
  EXPECT_EQ(w.durability().kind, dds::TRANSIENT_LOCAL_DURABILITY_QOS);
  EXPECT_EQ(r.durability().kind, dds::TRANSIENT_LOCAL_DURABILITY_QOS);
  EXPECT_EQ(w.history().depth, 1);
}

TEST(Qos, PayloadsMayGrowForLargeSequences) {
  const auto w = writer_qos(QosPreset::Sensor, dds::DataWriterQos());
  EXPECT_EQ(w.endpoint().history_memory_policy,
            eprosima::fastrtps::rtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE);
}

TEST(Qos, NamesRoundTrip) {
  for (QosPreset p : {QosPreset::Sensor, QosPreset::State, QosPreset::Latched}) {
    QosPreset back;
    ASSERT_TRUE(parse_qos(qos_name(p), back));
    EXPECT_EQ(back, p);
  }
  QosPreset unused;
  EXPECT_FALSE(parse_qos("fast", unused));
}

TEST(Qos, ContractFollowsTheDesignRule) {
  for (const auto& t : system_topics()) {
    const bool sensor = t.name.rfind("/sensors/", 0) == 0 || t.name.rfind("/vehicle/", 0) == 0;
    EXPECT_EQ(t.qos, sensor ? QosPreset::Sensor : QosPreset::State) << t.name;
  }
}

}  // namespace
}  // namespace milepost
