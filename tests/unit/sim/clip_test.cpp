// Clip pairs: the same seed gives the same bytes; both drives open as recordings with every topic
// of the contract at its rate, ground truth at 100 Hz; the scenario file reads back; pictures and
// PCD export work on a generated clip.
#include <gtest/gtest.h>

#include <cctype>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "milepost/common/topics.hpp"
#include "milepost/mcap/indexed_reader.hpp"
#include "milepost/record/recording.hpp"
#include "milepost/sim/clip.hpp"
#include "milepost/sim/pictures.hpp"
#include "scratch_dir.hpp"

namespace milepost::sim {
namespace {

namespace fs = std::filesystem;

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

TEST(ScenarioYaml, ReadsBackWithTheChanges) {
  Scenario s;
  s.name = "repavement_test";
  s.category = "repavement";
  s.description = "dots replaced by \"paint\"";
  s.length_m = 1234.5;
  s.road.start_northing = 3461234.567891;
  s.road.segments = {"line 300", "arc 200 -1500"};
  ChangeSpec c;
  c.kind = "shift_markings";
  c.start_m = 100.25;
  c.end_m = 600.5;
  c.lateral_shift_m = 0.45;
  s.changes = {c};
  ChangeSpec o;
  o.kind = "occlusion";
  o.side = "left";
  o.start_m = 10;
  o.end_m = 400;
  s.mapping_changes = {o};
  const ::milepost::test::ScratchDir scratch("milepost_clip_test_yaml");
  const fs::path& dir = scratch.path();
  const fs::path file = dir / "repavement_test.yaml";
  std::ofstream(file) << scenario_yaml(s);
  const Scenario back = load_scenario(file.string());
  EXPECT_EQ(back.category, s.category);
  EXPECT_EQ(back.description, s.description);
  EXPECT_EQ(back.length_m, s.length_m);
  EXPECT_EQ(back.road.start_northing, s.road.start_northing);
  EXPECT_EQ(back.road.segments, s.road.segments);
  ASSERT_EQ(back.changes.size(), 1u);
  EXPECT_EQ(back.changes[0].kind, "shift_markings");
  EXPECT_EQ(back.changes[0].start_m, 100.25);
  EXPECT_EQ(back.changes[0].end_m, 600.5);
  EXPECT_EQ(back.changes[0].lateral_shift_m, 0.45);
  ASSERT_EQ(back.mapping_changes.size(), 1u);
  EXPECT_EQ(back.mapping_changes[0].side, "left");
}

TEST(ClipMessages, CloudsKeepTheContractLimit) {
  Scan scan;
  scan.stamp = 1700000000123456789LL;
  scan.points.resize(msg::POINT_CLOUD_MAX_POINTS * 2 + 7);
  for (size_t i = 0; i < scan.points.size(); ++i) {
    scan.points[i] = ScanPoint{static_cast<float>(i), 0, 0, 1, static_cast<uint16_t>(i % 128), 1, -0.05f, 0, Material::Asphalt};
  }
  const msg::PointCloud c = to_message(scan, 4);
  EXPECT_EQ(c.x().size(), msg::POINT_CLOUD_MAX_POINTS);
  EXPECT_EQ(c.ring().size(), c.x().size());
  EXPECT_EQ(c.header().frame_id(), "base_link");
  EXPECT_EQ(c.header().seq(), 4u);
  EXPECT_EQ(c.header().stamp().sec(), 1700000000);
  EXPECT_EQ(c.header().stamp().nanosec(), 123456789u);
  EXPECT_FALSE(c.deskewed());
  for (size_t i = 1; i < c.x().size(); ++i) ASSERT_LT(c.x()[i - 1], c.x()[i]);  // order kept

  scan.points.resize(10);
  EXPECT_EQ(to_message(scan, 0).x().size(), 10u);
}

TEST(ClipMessages, GroundTruthCarriesTheTruth) {
  TruthState s;
  s.t = 1700000001000000000LL;
  s.position = {620001.5, 3460002.25, 181.0};
  s.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()));
  s.velocity_body = {30, 0.1, 0};
  s.odometer = 42.0;
  const msg::GroundTruth m = to_message(s, 9);
  EXPECT_EQ(m.pose().position().x(), 620001.5);
  EXPECT_EQ(m.pose().position().y(), 3460002.25);
  EXPECT_NEAR(m.pose().orientation().z(), std::sin(0.35), 1e-12);
  EXPECT_EQ(m.twist().linear().x(), 30.0);
  EXPECT_EQ(m.odometer(), 42.0);
  EXPECT_EQ(m.header().seq(), 9u);
}

// The first highway scenario of the catalog, or "" when the catalog is empty.
std::string highway_scenario() {
  for (const auto& f : catalog_files(MILEPOST_SCENARIOS_DIR)) {
    if (fs::path(f).stem().string().rfind("highway_", 0) == 0) return f;
  }
  return {};
}

struct TopicCount {
  size_t messages = 0;
  uint64_t first = 0, last = 0;
  bool ordered = true;
};

void check_drive(const fs::path& file) {
  SCOPED_TRACE(file.string());
  mcap::IndexedReader reader(file.string());
  EXPECT_EQ(reader.header().library, "milepost-record");
  std::map<std::string, TopicCount> counts;
  std::vector<uint64_t> gt_times;
  for (const auto& [id, ch] : reader.channels()) {
    std::string type;
    QosSpec qos;
    ASSERT_TRUE(record::parse_channel_metadata(ch.metadata, type, qos)) << ch.topic;
    const TopicSpec* spec = find_topic(ch.topic);
    ASSERT_NE(spec, nullptr) << ch.topic;
    EXPECT_EQ(type, spec->type);
    EXPECT_NE(ch.schema_id, 0) << ch.topic;
  }
  reader.read_messages({}, [&](const mcap::MessageView& v) {
    TopicCount& c = counts[v.channel.topic];
    if (c.messages == 0) c.first = v.message.log_time;
    if (v.message.log_time < c.last) c.ordered = false;
    c.last = v.message.log_time;
    ++c.messages;
    EXPECT_EQ(v.message.log_time, v.message.publish_time);
    if (v.channel.topic == topics::kGroundTruth) gt_times.push_back(v.message.log_time);
    return true;
  });
  ASSERT_EQ(counts.size(), 5u);
  const double duration = static_cast<double>(counts[topics::kGroundTruth].last - counts[topics::kGroundTruth].first) * 1e-9;
  ASSERT_GT(duration, 3.0);
  for (const std::string& t : {topics::kGroundTruth, topics::kImu, topics::kVehicleCommand, topics::kLidarPoints, topics::kGnss}) {
    const TopicSpec* spec = find_topic(t);
    const double expected = spec->rate_hz * duration;
    EXPECT_NEAR(static_cast<double>(counts[t].messages), expected, 0.05 * expected + 2.0) << t;
    EXPECT_TRUE(counts[t].ordered) << t;
  }
  for (size_t i = 1; i < gt_times.size(); ++i) ASSERT_EQ(gt_times[i] - gt_times[i - 1], 10000000u) << "ground truth at 100 Hz";
}

TEST(ClipPair, ShortClipIsDeterministicAndHasEveryTopicAtItsRate) {
  const std::string file = highway_scenario();
  if (file.empty()) GTEST_SKIP() << "no highway_ scenario in " << MILEPOST_SCENARIOS_DIR;
  const Scenario scenario = load_scenario(file);
  const ::milepost::test::ScratchDir scratch_a("milepost_clip_test_a"), scratch_b("milepost_clip_test_b");
  const fs::path &a = scratch_a.path(), &b = scratch_b.path();
  ClipOptions o;
  o.seed = 5;
  o.length_m = 200.0;
  o.out_dir = a.string();
  int progress_calls = 0;
  o.progress = [&](const ClipProgress&) { ++progress_calls; };
  const ClipResult ra = generate_clip_pair(scenario, o);
  o.out_dir = b.string();
  generate_clip_pair(scenario, o);
  EXPECT_EQ(progress_calls, 2 * (ra.mapping.scans + ra.test.scans));
  for (const char* name : {"mapping.mcap", "test.mcap", "scenario.yaml"}) {
    const std::string x = slurp(a / name), y = slurp(b / name);
    EXPECT_FALSE(x.empty()) << name;
    EXPECT_TRUE(x == y) << name << " differs between two runs with the same seed";
  }
  EXPECT_NE(slurp(a / "mapping.mcap"), slurp(a / "test.mcap"));
  check_drive(a / "mapping.mcap");
  check_drive(a / "test.mcap");
  EXPECT_GT(ra.test.points, 0u);

  const std::string png = render_clip(a.string());
  const cv::Mat img = cv::imread(png);
  EXPECT_GT(img.cols, 100);
  EXPECT_GT(img.rows, 100);

  const fs::path pcd = a / "scan3.pcd";
  export_pcd((a / "test.mcap").string(), 3, pcd.string());
  std::ifstream in(pcd);
  std::string line;
  size_t points = 0, rows = 0;
  while (std::getline(in, line)) {
    if (line.rfind("POINTS ", 0) == 0) points = std::stoul(line.substr(7));
    if (!line.empty() && (std::isdigit(static_cast<unsigned char>(line[0])) || line[0] == '-')) ++rows;
  }
  EXPECT_GT(points, 1000u);
  EXPECT_EQ(rows, points);
  EXPECT_THROW(export_pcd((a / "test.mcap").string(), 100000, (a / "none.pcd").string()), std::runtime_error);
}

}  // namespace
}  // namespace milepost::sim
