// The milepost-eval executable on small recordings written here: table, JSON, plot, exit codes.
#include <gtest/gtest.h>

#include <milepost/msg/serialization.hpp>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "milepost/common/topics.hpp"
#include "milepost/mcap/writer.hpp"
#include "milepost/record/recording.hpp"
#include "scratch_dir.hpp"
#include "synthetic_truth.hpp"
#include "tool_run.hpp"

namespace milepost::evaluation {
namespace {

namespace fs = std::filesystem;
using test::offset_estimate;
using test::Road;

using test_tools::ToolRun;

// The number after `key` in a JSON text; NaN when the key is missing.
double json_number(const std::string& json, const std::string& key) {
  const size_t at = json.find(key);
  if (at == std::string::npos) return std::nan("");
  return std::strtod(json.c_str() + at + key.size(), nullptr);
}

// The table row that starts with `metric`; empty when there is none.
std::string table_row(const std::string& table, const std::string& metric) {
  std::istringstream in(table);
  for (std::string line; std::getline(in, line);) {
    if (line.rfind(metric, 0) == 0) return line;
  }
  return "";
}

std::string slurp(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

// Writes milepost topics with the recorder's schemas and channel metadata.
class Recording {
 public:
  explicit Recording(const fs::path& path) : writer_(std::make_unique<mcap::Writer>(path.string())) {}
  template <typename T>
  void write(const std::string& topic, TimeNs t, const T& message) {
    auto it = channels_.find(topic);
    if (it == channels_.end()) {
      const TopicSpec* spec = find_topic(topic);
      const record::SchemaChoice choice = record::schema_for_type(spec->type);
      const uint16_t schema =
          writer_->add_schema(choice.name, choice.encoding, mcap::Bytes(choice.text.begin(), choice.text.end()));
      it = channels_.emplace(topic, writer_->add_channel(schema, topic, "cdr", record::channel_metadata(spec->type, {})))
               .first;
    }
    mcap::Message m;
    m.channel_id = it->second;
    m.log_time = static_cast<mcap::Timestamp>(t);
    m.publish_time = m.log_time;
    m.data = msg::serialize(message);
    writer_->write(m);
  }
  void close() { writer_->close(); }

 private:
  std::unique_ptr<mcap::Writer> writer_;
  std::map<std::string, uint16_t> channels_;
};

template <typename M>
void set_pose(M& m, const EstimateSample& e) {
  m.header().stamp(to_msg_time(e.stamp));
  m.header().frame_id("utm");
  m.pose().position().x(e.position.x());
  m.pose().position().y(e.position.y());
  m.pose().position().z(e.position.z());
  m.pose().orientation().x(e.orientation.x());
  m.pose().orientation().y(e.orientation.y());
  m.pose().orientation().z(e.orientation.z());
  m.pose().orientation().w(e.orientation.w());
}

msg::GroundTruth truth_message(const TruthSample& s) {
  EstimateSample e;
  e.stamp = s.stamp;
  e.position = s.position;
  e.orientation = s.orientation;
  msg::GroundTruth gt;
  set_pose(gt, e);
  gt.odometer(s.odometer);
  return gt;
}

struct RunSpec {
  bool truth = true;       // /ground_truth/pose at 100 Hz for 10 s
  bool output = true;      // /localization/output at 100 Hz
  bool lidar = false;      // /localization/lidar_pose at 10 Hz
  bool eskf = false;       // /localization/eskf at 100 Hz
  double lateral = 0.05;   // body-frame offset of every estimate, m
  double bad_lateral = 0;  // offset of the frames between 4 s and 5 s when nonzero
  double time_shift_s = 0; // added to every estimate stamp
};

void write_run(const fs::path& path, const RunSpec& spec) {
  Road road;
  road.radius = 600.0;
  Recording rec(path);
  for (int i = 0; i <= 1000; ++i) {
    const double t = i * 0.01;
    const TruthSample s = road.sample(t);
    if (spec.truth) rec.write(topics::kGroundTruth, s.stamp, truth_message(s));
    const double lat = (spec.bad_lateral != 0 && t >= 4.0 && t < 5.0) ? spec.bad_lateral : spec.lateral;
    EstimateSample e = offset_estimate(s, 0.1, lat, 0.0005);
    e.stamp += from_seconds(spec.time_shift_s);
    if (spec.output) {
      msg::LocalizationOutput m;
      set_pose(m, e);
      m.covariance()[0] = m.covariance()[7] = 0.01;
      m.covariance()[21] = 1e-6;
      m.status(i < 900 ? msg::STATUS_OK : msg::STATUS_DEGRADED);
      rec.write(topics::kOutput, e.stamp, m);
    }
    if (spec.eskf) {
      msg::Pva m;
      set_pose(m, e);
      m.covariance()[0] = m.covariance()[10] = 0.01;
      m.covariance()[80] = 1e-6;
      rec.write(topics::kEskf, e.stamp, m);
    }
    if (spec.lidar && i % 10 == 0) {
      msg::LidarPose m;
      set_pose(m, e);
      m.covariance()[0] = m.covariance()[7] = 0.01;
      m.covariance()[35] = 1e-6;
      rec.write(topics::kLidarPose, e.stamp, m);
    }
  }
  rec.close();
}

class EvalCliTest : public ::testing::Test {
 protected:

  ToolRun run(const std::string& args) const { return test_tools::run_tool("milepost-eval", args, dir_ / "stderr.txt"); }
  std::string q(const std::string& name) const { return "'" + (dir_ / name).string() + "'"; }
  ::milepost::test::ScratchDir scratch_{"milepost_eval_cli_test"};
  const fs::path dir_ = scratch_.path();
};

TEST_F(EvalCliTest, PassingRunPrintsTheTableWritesJsonAndPlotAndExitsZero) {
  RunSpec truth_only;
  truth_only.output = false;
  write_run(dir_ / "clip.mcap", truth_only);
  RunSpec est;
  est.truth = false;
  write_run(dir_ / "run.mcap", est);
  const ToolRun r = run("--truth " + q("clip.mcap") + " --estimate " + q("run.mcap") + " --name curve_1 --json " +
                        q("m.json") + " --plot " + q("errors.png"));
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("clip curve_1: PASS"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("lateral RMSE (m)"), std::string::npos) << r.out;
  const std::string lat = table_row(r.out, "lateral max |error| (m)");
  EXPECT_NE(lat.find(" 0.0500 "), std::string::npos) << lat;
  EXPECT_NE(lat.find("<= 0.20"), std::string::npos) << lat;
  EXPECT_NE(lat.find("pass"), std::string::npos) << lat;
  const std::string lon = table_row(r.out, "longitudinal max |error| (m)");
  EXPECT_NE(lon.find(" 0.1000 "), std::string::npos) << lon;
  EXPECT_NE(lon.find("<= 0.50"), std::string::npos) << lon;
  EXPECT_NE(r.out.find("1001 evaluated of 1001 estimates"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("availability (% OK)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("900 / 101 / 0"), std::string::npos) << r.out;

  const std::string json = slurp(dir_ / "m.json");
  for (const char* key : {"\"thresholds\":{\"lateral_m\":0.2,\"longitudinal_m\":0.5,\"yaw_deg\":0.3}",
                          "\"name\":\"curve_1\"", "\"passed\":true", "\"estimate_type\":\"milepost::msg::LocalizationOutput\"",
                          "\"frames\":1001", "\"failed_frames\":0", "\"nees\":{\"frames\":1001,\"skipped\":0", "\"status\":{\"ok\":900,\"degraded\":101,\"lost\":0}",
                          "\"totals\":{\"clips\":1,\"passed\":1,\"failed\":0,"}) {
    EXPECT_NE(json.find(key), std::string::npos) << key << "\n" << json;
  }
  EXPECT_NEAR(json_number(json, "\"lateral\":{\"rmse_m\":"), 0.05, 1e-8);
  EXPECT_NEAR(json_number(json, "\"longitudinal\":{\"rmse_m\":"), 0.1, 1e-8);
  EXPECT_NEAR(json_number(json, "\"yaw\":{\"rmse_deg\":"), 0.0005 * 180 / M_PI, 1e-8);
  EXPECT_NEAR(json_number(json, "\"availability\":"), 900.0 / 1001.0, 1e-12);
  EXPECT_NEAR(json_number(json, "\"distance_m\":"), 250.0, 1e-6);
  ASSERT_TRUE(fs::exists(dir_ / "errors.png"));
  EXPECT_GT(fs::file_size(dir_ / "errors.png"), 1000u);
}

TEST_F(EvalCliTest, AFrameOverTheLateralThresholdFailsTheClipWithExitOne) {
  RunSpec spec;
  spec.bad_lateral = 0.25;
  write_run(dir_ / "both.mcap", spec);
  const ToolRun r = run("--truth " + q("both.mcap") + " --estimate " + q("both.mcap") + " --json - --plot " +
                        q("fail.png"));
  EXPECT_EQ(r.code, 1) << r.out << r.err;
  // --json - puts the JSON on stdout and the table on stderr.
  EXPECT_NE(r.out.find("\"passed\":false"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"failed_frames\":100"), std::string::npos) << r.out;
  EXPECT_NE(r.err.find("clip both: FAIL"), std::string::npos) << r.err;
  const std::string lat = table_row(r.err, "lateral max |error| (m)");
  EXPECT_NE(lat.find(" 0.2500 "), std::string::npos) << lat;
  EXPECT_NE(lat.find("FAIL"), std::string::npos) << lat;
  EXPECT_NE(table_row(r.err, "longitudinal max |error| (m)").find("pass"), std::string::npos) << r.err;
  EXPECT_TRUE(fs::exists(dir_ / "fail.png"));
}

TEST_F(EvalCliTest, FrameCsvHasOneLinePerFrameWithItsErrorSigmaStatusAndFlag) {
  RunSpec spec;
  spec.bad_lateral = 0.35;  // 4-5 s, status OK, reported lateral std 0.1 m: a 3-sigma of 0.3 m misses it
  write_run(dir_ / "both.mcap", spec);
  const ToolRun r = run("--truth " + q("both.mcap") + " --estimate " + q("both.mcap") + " --csv " + q("f.csv"));
  EXPECT_EQ(r.code, 1) << r.out << r.err;
  std::istringstream in(slurp(dir_ / "f.csv"));
  std::string header;
  ASSERT_TRUE(std::getline(in, header));
  EXPECT_EQ(header.rfind("stamp_ns,time_s,distance_m,longitudinal_m,lateral_m,", 0), 0u) << header;
  int rows = 0, failed = 0, failed_flagged = 0, degraded = 0;
  for (std::string line; std::getline(in, line); ++rows) {
    std::vector<std::string> cells;
    std::stringstream ls(line);
    for (std::string c; std::getline(ls, c, ',');) cells.push_back(c);
    ASSERT_EQ(cells.size(), 15u) << line;
    const double lateral = std::stod(cells[4]);
    const bool fails = cells[13] == "1", flagged = cells[14] == "1";
    EXPECT_NEAR(std::stod(cells[8]), 0.1, 1e-4) << line;  // sigma_lateral_m
    EXPECT_EQ(fails, std::fabs(lateral) > 0.2) << line;
    if (fails) ++failed;
    if (fails && flagged) ++failed_flagged;
    if (cells[10] == "DEGRADED") {
      ++degraded;
      EXPECT_TRUE(flagged) << line;
    }
  }
  EXPECT_EQ(rows, 1001);
  EXPECT_EQ(failed, 100);
  EXPECT_EQ(failed_flagged, 0);
  EXPECT_EQ(degraded, 101);
}

TEST_F(EvalCliTest, ThresholdOverrideChangesTheVerdict) {
  RunSpec spec;
  spec.bad_lateral = 0.25;
  write_run(dir_ / "both.mcap", spec);
  const std::string base = "--truth " + q("both.mcap") + " --estimate " + q("both.mcap");
  EXPECT_EQ(run(base + " --set thresholds.lateral_m=0.3").code, 0);
  const ToolRun bad = run(base + " --set thresholds.lateral_m=-1");
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("thresholds.lateral_m"), std::string::npos) << bad.err;
}

TEST_F(EvalCliTest, LidarPoseAndEskfTopicsAreEvaluatedWithTheirTypes) {
  RunSpec spec;
  spec.output = false;
  spec.lidar = true;
  spec.eskf = true;
  write_run(dir_ / "both.mcap", spec);
  const std::string base = "--truth " + q("both.mcap") + " --estimate " + q("both.mcap") + " --json - ";
  const ToolRun lidar = run(base + "--topic /localization/lidar_pose");
  EXPECT_EQ(lidar.code, 0) << lidar.err;
  EXPECT_NE(lidar.out.find("\"estimate_type\":\"milepost::msg::LidarPose\""), std::string::npos) << lidar.out;
  EXPECT_NE(lidar.out.find("\"frames\":101"), std::string::npos) << lidar.out;
  const ToolRun eskf = run(base + "--topic /localization/eskf");
  EXPECT_EQ(eskf.code, 0) << eskf.err;
  EXPECT_NE(eskf.out.find("\"estimate_type\":\"milepost::msg::Pva\""), std::string::npos) << eskf.out;
  EXPECT_NE(eskf.out.find("\"frames\":1001"), std::string::npos) << eskf.out;
}

TEST_F(EvalCliTest, MissingEstimateTopicExitsTwoNamingIt) {
  RunSpec spec;
  write_run(dir_ / "both.mcap", spec);
  const ToolRun r = run("--truth " + q("both.mcap") + " --estimate " + q("both.mcap") + " --topic /localization/eskf");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("no topic /localization/eskf (topics: /ground_truth/pose, /localization/output)"),
            std::string::npos)
      << r.err;
}

TEST_F(EvalCliTest, MissingTruthTopicExitsTwo) {
  RunSpec spec;
  spec.truth = false;
  write_run(dir_ / "run.mcap", spec);
  const ToolRun r = run("--truth " + q("run.mcap") + " --estimate " + q("run.mcap"));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("no topic /ground_truth/pose"), std::string::npos) << r.err;
}

TEST_F(EvalCliTest, WrongTypeOnTheEstimateTopicExitsTwo) {
  write_run(dir_ / "both.mcap", RunSpec{});
  const ToolRun r = run("--truth " + q("both.mcap") + " --estimate " + q("both.mcap") + " --topic /ground_truth/pose");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("carries milepost::msg::GroundTruth, expected milepost::msg::LidarPose"), std::string::npos)
      << r.err;
}

TEST_F(EvalCliTest, NoOverlapWithTheTruthExitsTwo) {
  RunSpec spec;
  spec.time_shift_s = 60.0;
  write_run(dir_ / "both.mcap", spec);
  const ToolRun r = run("--truth " + q("both.mcap") + " --estimate " + q("both.mcap"));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("no estimate lies within the truth's time span (1001 estimates: 1001 outside the truth"),
            std::string::npos)
      << r.err;
}

TEST_F(EvalCliTest, MissingOrCorruptFilesAndBadOptionsExitTwo) {
  std::ofstream(dir_ / "junk.mcap") << "not an mcap file";
  const ToolRun junk = run("--truth " + q("junk.mcap") + " --estimate " + q("junk.mcap"));
  EXPECT_EQ(junk.code, 2);
  EXPECT_NE(junk.err.find("not a readable MCAP file"), std::string::npos) << junk.err;
  const ToolRun missing = run("--truth " + q("nope.mcap") + " --estimate " + q("nope.mcap"));
  EXPECT_EQ(missing.code, 2);
  EXPECT_NE(missing.err.find("nope.mcap: no such file"), std::string::npos) << missing.err;
  EXPECT_EQ(run("--truth " + q("nope.mcap")).code, 2);
  EXPECT_EQ(run("--bogus").code, 2);
  const ToolRun help = run("--help");
  EXPECT_EQ(help.code, 0);
  EXPECT_NE(help.out.find("--truth CLIP.mcap"), std::string::npos);
}

TEST_F(EvalCliTest, SeveralPairsPrintASummaryWithTotals) {
  write_run(dir_ / "good.mcap", RunSpec{});
  RunSpec bad;
  bad.bad_lateral = -0.3;
  write_run(dir_ / "bad.mcap", bad);
  const ToolRun r = run("--truth " + q("good.mcap") + " --estimate " + q("good.mcap") + " --truth " + q("bad.mcap") +
                        " --estimate " + q("bad.mcap") + " --plot " + q("p.png") + " --json " + q("all.json"));
  EXPECT_EQ(r.code, 1) << r.out << r.err;
  EXPECT_NE(r.out.find("clips passed: 1 / 2"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("good "), std::string::npos) << r.out;
  EXPECT_TRUE(fs::exists(dir_ / "p_good.png"));
  EXPECT_TRUE(fs::exists(dir_ / "p_bad.png"));
  EXPECT_NE(r.out.find("by category: good 1 / 1, bad 0 / 1"), std::string::npos) << r.out;
  const std::string json = slurp(dir_ / "all.json");
  EXPECT_NE(json.find("\"totals\":{\"clips\":2,\"passed\":1,\"failed\":1,\"categories\":{\"good\":{\"clips\":1,\"passed\":1},\"bad\":{\"clips\":1,\"passed\":0}}}"),
            std::string::npos)
      << json;
}

TEST_F(EvalCliTest, SummaryModeEvaluatesEverySubdirectory) {
  for (const char* clip : {"highway_1", "highway_2", "occlusion_2"}) fs::create_directories(dir_ / "runs" / clip);
  RunSpec truth_only;
  truth_only.output = false;
  write_run(dir_ / "runs" / "highway_1" / "test.mcap", truth_only);
  RunSpec est;
  est.truth = false;
  write_run(dir_ / "runs" / "highway_1" / "run.mcap", est);
  write_run(dir_ / "runs" / "occlusion_2" / "run.mcap", RunSpec{});  // its own truth
  RunSpec failing;
  failing.bad_lateral = 0.4;
  write_run(dir_ / "runs" / "highway_2" / "run.mcap", failing);
  const ToolRun r = run("--summary " + q("runs"));
  EXPECT_EQ(r.code, 1) << r.out << r.err;
  EXPECT_NE(table_row(r.out, "highway_1 ").find("PASS"), std::string::npos) << r.out;
  EXPECT_NE(table_row(r.out, "highway_2 ").find("FAIL"), std::string::npos) << r.out;
  EXPECT_NE(table_row(r.out, "occlusion_2 ").find("PASS"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("clips passed: 2 / 3"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("by category: highway 1 / 2, occlusion 1 / 1"), std::string::npos) << r.out;
  EXPECT_EQ(run("--summary " + q("empty_dir_that_is_missing")).code, 2);

  // A clip that cannot be evaluated is named, the others still tabled, and the exit code is 2.
  fs::create_directories(dir_ / "runs" / "urban_1");
  RunSpec no_estimates;
  no_estimates.output = false;
  write_run(dir_ / "runs" / "urban_1" / "run.mcap", no_estimates);
  const ToolRun broken = run("--summary " + q("runs"));
  EXPECT_EQ(broken.code, 2);
  EXPECT_NE(broken.err.find("clip urban_1: "), std::string::npos) << broken.err;
  EXPECT_NE(broken.err.find("no topic /localization/output"), std::string::npos) << broken.err;
  EXPECT_NE(broken.out.find("clips passed: 2 / 3"), std::string::npos) << broken.out;
}

}  // namespace
}  // namespace milepost::evaluation
