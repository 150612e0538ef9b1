// Reading truth and estimates from MCAP: how the type is told, and what is refused.
#include <gtest/gtest.h>

#include <milepost/msg/serialization.hpp>

#include <filesystem>
#include <string>

#include "milepost/common/topics.hpp"
#include "milepost/evaluation/recording_input.hpp"
#include "milepost/mcap/writer.hpp"
#include "milepost/record/recording.hpp"
#include "synthetic_truth.hpp"
#include "scratch_dir.hpp"

namespace milepost::evaluation {
namespace {

namespace fs = std::filesystem;

class RecordingInputTest : public ::testing::Test {
 protected:

  // Ten LidarPose messages on `topic`, stamped 0.1 s apart.
  void write_lidar_poses(uint16_t schema_choice, const mcap::KeyValueMap& metadata, const std::string& topic,
                         const std::string& encoding = "cdr", bool garbage = false) {
    mcap::Writer w(path_);
    uint16_t schema = 0;
    if (schema_choice == 1) {
      const record::SchemaChoice c = record::schema_for_type("milepost::msg::LidarPose");
      schema = w.add_schema(c.name, c.encoding, mcap::Bytes(c.text.begin(), c.text.end()));
    }
    const uint16_t channel = w.add_channel(schema, topic, encoding, metadata);
    for (int i = 0; i < 10; ++i) {
      msg::LidarPose m;
      m.header().stamp(to_msg_time(test::kT0 + from_seconds(0.1 * i)));
      m.pose().position().x(500000.0 + i);
      m.pose().orientation().w(1.0);
      mcap::Message msg;
      msg.channel_id = channel;
      msg.log_time = static_cast<mcap::Timestamp>(test::kT0 + from_seconds(0.1 * i));
      msg.data = garbage ? mcap::Bytes{1, 2, 3} : msg::serialize(m);
      w.write(msg);
    }
    w.close();
  }
  ::milepost::test::ScratchDir scratch_{"milepost_eval_input_test"};
  const std::string path_ = scratch_.file("estimates.mcap");
};

TEST_F(RecordingInputTest, TheSchemaNameTellsTheType) {
  write_lidar_poses(1, {}, "/some/other/topic");
  const EstimateStream s = read_estimates(path_, "/some/other/topic");
  EXPECT_EQ(s.type, EstimateType::LidarPose);
  ASSERT_EQ(s.samples.size(), 10u);
  EXPECT_DOUBLE_EQ(s.samples[3].position.x(), 500003.0);
  EXPECT_EQ(s.samples[3].stamp, test::kT0 + from_seconds(0.3));
}

TEST_F(RecordingInputTest, ASchemalessChannelIsToldByItsDdsTypeMetadata) {
  write_lidar_poses(0, {{"dds_type", "milepost::msg::LidarPose"}}, "/replayed/pose");
  EXPECT_EQ(read_estimates(path_, "/replayed/pose").type, EstimateType::LidarPose);
}

TEST_F(RecordingInputTest, ASchemalessContractTopicTakesTheContractsType) {
  write_lidar_poses(0, {}, topics::kLidarPose);
  EXPECT_EQ(read_estimates(path_, topics::kLidarPose).type, EstimateType::LidarPose);
  write_lidar_poses(0, {}, "/not/in/the/contract");
  try {
    read_estimates(path_, "/not/in/the/contract");
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("type is unknown"), std::string::npos) << e.what();
  }
}

TEST_F(RecordingInputTest, AnEncodingOtherThanCdrIsRefused) {
  write_lidar_poses(1, {}, topics::kLidarPose, "json");
  EXPECT_THROW(read_estimates(path_, topics::kLidarPose), InputError);
}

TEST_F(RecordingInputTest, AnUndecodablePayloadIsAnInputError) {
  write_lidar_poses(1, {}, topics::kLidarPose, "cdr", true);
  try {
    read_estimates(path_, topics::kLidarPose);
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot decode"), std::string::npos) << e.what();
  }
}

TEST_F(RecordingInputTest, AnEstimateTypeOnTheTruthTopicIsRefused) {
  write_lidar_poses(1, {}, topics::kGroundTruth);
  try {
    read_truth(path_, topics::kGroundTruth);
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("carries milepost::msg::LidarPose, expected milepost::msg::GroundTruth"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace milepost::evaluation
