// A decoded value as YAML (as `ros2 topic echo` prints it) and as JSON.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "cdr_test_messages.hpp"

namespace {

using namespace milepost::cdr_test;

// ---------------------------------------------------------------------------------------------
// Printing

TEST(ToYaml, PrintsNestedFieldsAndEnumLabelsLikeRos2Echo) {
  msg::LidarPose m = sample_lidar_pose();
  cdr::Value v = cdr::decode(reg().get_struct("milepost::msg::LidarPose"), msg::serialize(m));
  const std::string y = cdr::to_yaml(v);
  EXPECT_EQ(y.rfind("header:\n  stamp:\n    sec: 1700000000\n    nanosec: 123456789\n  frame_id: map\n  seq: 42\n", 0), 0u)
      << y;
  EXPECT_NE(y.find("\nstatus: STATUS_DEGRADED\n"), std::string::npos) << y;
  EXPECT_NE(y.find("\ncovariance:\n- 1e-09\n- 0.0\n"), std::string::npos) << y;
  EXPECT_NE(y.find("\n    w: 1.0\n"), std::string::npos) << y;
  EXPECT_NE(y.find("  yaw_pdf:\n  - 0.5\n  - 0.25\n  - 0.1\n"), std::string::npos) << y;
  EXPECT_NE(y.find("  lateral_pdf: []\n"), std::string::npos) << y;

  YAML::Node doc = YAML::Load(y);
  EXPECT_EQ(doc["header"]["stamp"]["sec"].as<int64_t>(), 1700000000);
  EXPECT_EQ(doc["header"]["frame_id"].as<std::string>(), "map");
  EXPECT_EQ(doc["pose"]["position"]["x"].as<double>(), 512345.25);
  EXPECT_EQ(doc["reason"].as<std::string>(), "REASON_MULTI_MODAL");
  EXPECT_EQ(doc["fused"]["yaw_pdf"][2].as<float>(), 0.1f);
  EXPECT_EQ(doc["dropped_scans"].as<uint64_t>(), std::numeric_limits<uint64_t>::max());
}

TEST(ToYaml, QuotesStringsThatWouldReadBackAsSomethingElse) {
  msg::Diagnostics d;
  d.component_name("");
  d.hostname("true");
  d.message("a: b\nline two");
  d.counters().resize(2);
  d.counters()[0].key("42");
  d.counters()[1].key("it's");
  cdr::Value v = cdr::decode(reg().get_struct("milepost::msg::Diagnostics"), msg::serialize(d));
  const std::string y = cdr::to_yaml(v);
  YAML::Node doc = YAML::Load(y);
  EXPECT_EQ(doc["component_name"].as<std::string>(), "") << y;
  EXPECT_EQ(doc["hostname"].as<std::string>(), "true") << y;
  EXPECT_EQ(doc["message"].as<std::string>(), "a: b\nline two") << y;
  EXPECT_EQ(doc["counters"][0]["key"].as<std::string>(), "42") << y;
  EXPECT_EQ(doc["counters"][1]["key"].as<std::string>(), "it's") << y;
  EXPECT_NE(y.find("counters:\n- key: '42'\n  value: 0\n- key: it's\n"), std::string::npos) << y;
  EXPECT_NE(y.find("\nvalues: []\n"), std::string::npos) << y;
}

TEST(ToYaml, TruncatesLongListsUnlessFull) {
  msg::PointCloud cloud;
  cloud.x().resize(100);
  for (size_t i = 0; i < 100; ++i) cloud.x()[i] = static_cast<float>(i);
  cdr::Value v = cdr::decode(reg().get_struct("milepost::msg::PointCloud"), msg::serialize(cloud));
  auto x_items = [](const std::string& y) {
    size_t b = y.find("\nx:\n") + 4, e = y.find("\ny:");
    std::string block = y.substr(b, e - b + 1);
    return std::count(block.begin(), block.end(), '\n');
  };
  const std::string brief = cdr::to_yaml(v);
  EXPECT_EQ(x_items(brief), 17) << brief;
  EXPECT_NE(brief.find("- 15.0\n- ... (84 more)\ny: []\n"), std::string::npos) << brief;
  EXPECT_EQ(YAML::Load(brief)["x"].size(), 17u);

  const std::string three = cdr::to_yaml(v, {3});
  EXPECT_NE(three.find("\nx:\n- 0.0\n- 1.0\n- 2.0\n- ... (97 more)\n"), std::string::npos) << three;

  const std::string full = cdr::to_yaml(v, {0});
  EXPECT_EQ(x_items(full), 100) << full;
  EXPECT_EQ(full.find("more)"), std::string::npos);
  EXPECT_EQ(YAML::Load(full)["x"][99].as<float>(), 99.0f);
}

TEST(ToYaml, NestsListsOfStructsAndArraysOfArrays) {
  idl::TypeRegistry r = registry_of("module t { struct P { long a; long b; }; struct S { P ps[2]; long m[2][2]; }; };");
  char buf[128] = {};
  eprosima::fastcdr::FastBuffer fb(buf, sizeof buf);
  eprosima::fastcdr::Cdr ser(fb, eprosima::fastcdr::Cdr::DEFAULT_ENDIAN, eprosima::fastcdr::Cdr::DDS_CDR);
  ser.serialize_encapsulation();
  for (int32_t i : {1, 2, 3, 4, 5, 6, 7, 8}) ser << i;
  cdr::Value v = cdr::decode(r.get_struct("t::S"), std::vector<uint8_t>(buf, buf + ser.getSerializedDataLength()));
  EXPECT_EQ(cdr::to_yaml(v), "ps:\n- a: 1\n  b: 2\n- a: 3\n  b: 4\nm:\n- - 5\n  - 6\n- - 7\n  - 8\n");
  EXPECT_EQ(cdr::to_json(v), R"({"ps":[{"a":1,"b":2},{"a":3,"b":4}],"m":[[5,6],[7,8]]})");
}

TEST(ToYaml, PrintsFloatsAsPythonReprDoes) {
  idl::TypeRegistry r = registry_of("struct F { double d[10]; float f[2]; };");
  char buf[256] = {};
  eprosima::fastcdr::FastBuffer fb(buf, sizeof buf);
  eprosima::fastcdr::Cdr ser(fb, eprosima::fastcdr::Cdr::DEFAULT_ENDIAN, eprosima::fastcdr::Cdr::DDS_CDR);
  ser.serialize_encapsulation();
  for (double d : {0.0, -0.0, 1.0, 0.0001, 1e-05, 1e15, 1e16, 1.0 / 3.0, -512345.25, 123456789.125}) ser << d;
  ser << 0.1f << 3e38f;
  cdr::Value v = cdr::decode(r.get_struct("F"), std::vector<uint8_t>(buf, buf + ser.getSerializedDataLength()));
  EXPECT_EQ(cdr::to_yaml(v),
            "d:\n- 0.0\n- -0.0\n- 1.0\n- 0.0001\n- 1e-05\n- 1000000000000000.0\n- 1e+16\n"
            "- 0.3333333333333333\n- -512345.25\n- 123456789.125\nf:\n- 0.1\n- 3e+38\n");
}

TEST(ToJson, IsOneLineAtFullPrecision) {
  msg::LidarPose m = sample_lidar_pose();
  m.covariance()[1] = 1.0 / 3.0;
  m.covariance()[2] = std::numeric_limits<double>::quiet_NaN();
  m.fused().lateral_pdf({1.0f / 3.0f});
  m.header().frame_id("quote\" slash\\ tab\t");
  cdr::Value v = cdr::decode(reg().get_struct("milepost::msg::LidarPose"), msg::serialize(m));
  const std::string j = cdr::to_json(v);
  EXPECT_EQ(j.find('\n'), std::string::npos);
  EXPECT_EQ(j.rfind(R"({"header":{"stamp":{"sec":1700000000,"nanosec":123456789},"frame_id":"quote\" slash\\ tab\t","seq":42})", 0), 0u) << j;
  EXPECT_NE(j.find(R"("covariance":[1e-09,0.3333333333333333,null,)"), std::string::npos) << j;
  EXPECT_NE(j.find(R"("status":"STATUS_DEGRADED")"), std::string::npos) << j;
  EXPECT_NE(j.find(R"("dropped_scans":18446744073709551615})"), std::string::npos) << j;
  // A float32 as its exact double value: lossless whatever precision the reader uses.
  EXPECT_NE(j.find(R"("lateral_pdf":[0.3333333432674408])"), std::string::npos) << j;
  EXPECT_NE(j.find(R"("yaw_pdf":[0.5,0.25,0.10000000149011612])"), std::string::npos) << j;

  YAML::Node doc = YAML::Load(j);  // JSON is YAML flow syntax
  EXPECT_EQ(doc["covariance"][1].as<double>(), 1.0 / 3.0);
  EXPECT_EQ(doc["header"]["frame_id"].as<std::string>(), "quote\" slash\\ tab\t");
}

}  // namespace
