// The catalog benchmark: its plan (globs, seeds, shards), a clip's result as JSON and back, the
// report's pooling, and the Kubernetes Indexed Job manifest's command line run for its shards
// locally on short clips, then merged into one report.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <sstream>

#include "milepost/evaluation/benchmark.hpp"
#include "scratch_dir.hpp"
#include "tool_run.hpp"

namespace milepost::evaluation::benchmark {
namespace {

namespace fs = std::filesystem;

TEST(BenchmarkPlan, GlobsSeedsAndShardsCoverThePlanOnceEach) {
  const std::vector<std::string> names = {"highway_1", "highway_2", "occlusion_1", "urban_1", "urban_2"};
  EXPECT_EQ(select_scenarios(names, "highway_*,urban_2"), (std::vector<std::string>{"highway_1", "highway_2", "urban_2"}));
  EXPECT_EQ(select_scenarios(names, "*").size(), names.size());
  EXPECT_THROW(select_scenarios(names, "terrain_*"), std::invalid_argument);
  EXPECT_EQ(parse_seeds("1-2"), (std::pair<uint64_t, uint64_t>{1, 2}));
  EXPECT_EQ(parse_seeds("7"), (std::pair<uint64_t, uint64_t>{7, 7}));
  EXPECT_THROW(parse_seeds("2-1"), std::invalid_argument);
  EXPECT_THROW(parse_seeds("a"), std::invalid_argument);
  EXPECT_THROW(parse_shard("3/3"), std::invalid_argument);
  EXPECT_THROW(parse_shard("1"), std::invalid_argument);
  const std::vector<ClipSpec> all = plan(names, {1, 2});
  ASSERT_EQ(all.size(), 10u);
  std::set<std::string> seen;
  for (int i = 0; i < 3; ++i) {
    for (const ClipSpec& c : plan(names, {1, 2}, parse_shard(std::to_string(i) + "/3"))) {
      EXPECT_TRUE(seen.insert(c.name()).second) << c.name() << " in two shards";
    }
  }
  EXPECT_EQ(seen.size(), all.size());
  EXPECT_EQ(all.front().name(), "highway_1_s1");
  EXPECT_EQ(all.front().category(), "highway");
}

ClipMetrics metrics(uint64_t frames, uint64_t failed, double lat_rmse, double lon_max) {
  ClipMetrics m;
  m.estimates = m.frames = frames;
  m.failed_frames = failed;
  m.fail_percent = 100.0 * failed / frames;
  m.lateral.rmse = lat_rmse;
  m.longitudinal.max_abs = lon_max;
  m.nees.frames = frames;
  m.nees.normalized_mean = 1.5;
  m.nees.mean = 4.5;
  m.nees.expected = 3.0;
  m.nees.within_bound_share = std::nan("");  // null in JSON, NaN back
  m.integrity = {failed, failed / 2, frames - failed, 3};
  m.availability = 0.9;
  m.status = {frames - 5, 5, 0};
  m.passed = failed == 0;
  return m;
}

TEST(BenchmarkResult, AClipResultReadsBackFromItsJson) {
  ClipResult r;
  r.spec = {"terrain_mow_4", 2};
  r.length_m = 1000.0;
  r.preset = "default";
  r.mode = "fused";
  r.run_key = "0123abcd";
  r.plot = "plots/terrain_mow_4_s2.png";
  r.times = {40.5, 8.25, 12.0, 1.5};
  r.localizer_ms_per_scan = 31.5;
  r.topics["output"] = metrics(3000, 10, 0.021, 0.7);
  r.topics["lidar_pose"] = metrics(300, 0, 0.015, 0.2);
  const ClipResult back = clip_result_from_json(to_json(r), "result.json");
  EXPECT_EQ(back.spec.name(), "terrain_mow_4_s2");
  EXPECT_EQ(back.run_key, r.run_key);
  EXPECT_EQ(back.plot, r.plot);
  EXPECT_DOUBLE_EQ(back.times.map_s, 8.25);
  ASSERT_EQ(back.topics.size(), 2u);
  const ClipMetrics& m = back.topics.at("output");
  EXPECT_EQ(m.failed_frames, 10u);
  EXPECT_DOUBLE_EQ(m.lateral.rmse, 0.021);
  EXPECT_DOUBLE_EQ(m.longitudinal.max_abs, 0.7);
  EXPECT_EQ(m.integrity.failed_flagged, 5u);
  EXPECT_EQ(m.integrity.good_flagged, 3u);
  EXPECT_TRUE(std::isnan(m.nees.within_bound_share));
  EXPECT_FALSE(back.passed());
  EXPECT_THROW(clip_result_from_json("{\"scenario\": \"x\"}", "bad.json"), InputError);
}

TEST(BenchmarkReport, PoolsRmseOverFramesAndCountsClipFailsPerCategory) {
  std::vector<ClipResult> rs(3);
  rs[0].spec = {"highway_1", 1};
  rs[0].topics["output"] = metrics(100, 0, 0.03, 0.1);
  rs[1].spec = {"highway_2", 1};
  rs[1].topics["output"] = metrics(300, 30, 0.01, 0.9);
  rs[2].spec = {"urban_1", 1};
  rs[2].topics["output"] = metrics(200, 0, 0.02, 0.1);
  const Pooled h = pool(rs, "output", "highway");
  EXPECT_EQ(h.clips, 2u);
  EXPECT_EQ(h.passed, 1u);
  EXPECT_NEAR(h.lateral_rmse, std::sqrt((100 * 0.03 * 0.03 + 300 * 0.01 * 0.01) / 400.0), 1e-12);
  EXPECT_DOUBLE_EQ(h.longitudinal_max, 0.9);
  EXPECT_EQ(h.integrity.failed, 30u);
  EXPECT_EQ(h.integrity.failed_flagged, 15u);
  const std::string md = report_markdown(rs, ReportInfo{});
  EXPECT_NE(md.find("| highway | 1 / 2 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| urban | 0 / 1 |"), std::string::npos) << md;
  EXPECT_NE(md.find("## Urban accuracy"), std::string::npos);
  const YAML::Node j = YAML::Load(report_json(rs, ReportInfo{}));
  EXPECT_EQ(j["totals"]["output"]["categories"]["highway"]["passed"].as<int>(), 1);
  EXPECT_EQ(j["clips"].size(), 3u);
}

// The Indexed Job's command line, run here for each of its shards (JOB_COMPLETION_INDEX as the Job
// controller sets it) with the manifest's environment, on short clips, then merged.
TEST(BenchmarkJob, TheKubernetesManifestsCommandRunsItsShardsAndTheyMerge) {
  const YAML::Node job = YAML::LoadFile(std::string(MILEPOST_SOURCE_DIR) + "/docker/benchmark-job.yaml");
  EXPECT_EQ(job["kind"].as<std::string>(), "Job");
  EXPECT_EQ(job["spec"]["completionMode"].as<std::string>(), "Indexed");
  const YAML::Node c = job["spec"]["template"]["spec"]["containers"][0];
  std::map<std::string, std::string> env;
  for (const YAML::Node& e : c["env"]) env[e["name"].as<std::string>()] = e["value"].as<std::string>();
  EXPECT_EQ(std::to_string(job["spec"]["completions"].as<int>()), env.at("SHARDS"));
  EXPECT_EQ(job["spec"]["parallelism"].as<int>(), job["spec"]["completions"].as<int>());
  std::vector<std::string> command;
  for (const YAML::Node& a : c["command"]) command.push_back(a.as<std::string>());
  ASSERT_EQ(command.size(), 3u);
  ASSERT_EQ(command[0], "sh");
  ASSERT_EQ(command[1], "-c");

  const ::milepost::test::ScratchDir scratch("milepost_benchmark_job_test");
  const fs::path& dir = scratch.path();
  // The manifest's environment with a small plan: two clips of 80 m, one per shard.
  env["SHARDS"] = "2";
  env["SCENARIOS"] = "urban_1";
  env["SEEDS"] = "1-2";
  env["LENGTH_M"] = "80";
  env["WORK_DIR"] = (dir / "cache").string();
  env["RESULTS_DIR"] = (dir / "results").string();
  auto quote = [](const std::string& s) {
    std::string q = "'";
    for (char ch : s) q += ch == '\'' ? std::string("'\\''") : std::string(1, ch);
    return q + "'";
  };
  for (int shard = 0; shard < 2; ++shard) {
    std::string cmd = "cd " + quote(MILEPOST_SOURCE_DIR) + " && env PATH=" + quote(std::string(MILEPOST_BIN_DIR) + ":" + std::getenv("PATH")) +
                      " JOB_COMPLETION_INDEX=" + std::to_string(shard);
    for (const auto& [k, v] : env) cmd += " " + k + "=" + quote(v);
    const fs::path log = dir / ("shard" + std::to_string(shard) + ".log");
    cmd += " sh -c " + quote(command[2]) + " > " + quote(log.string()) + " 2>&1";
    EXPECT_EQ(std::system(cmd.c_str()), 0) << "shard " << shard << ":\n"
                                           << std::string(std::istreambuf_iterator<char>(std::ifstream(log).rdbuf()), {});
    EXPECT_TRUE(fs::exists(dir / "results" / ("shard-" + std::to_string(shard)) / "report.md"));
  }
  const test_tools::ToolRun merge = test_tools::run_tool(
      "milepost-benchmark", "merge --out " + test_tools::quoted(dir / "all") + " " + test_tools::quoted(dir / "results" / "shard-0") +
                                " " + test_tools::quoted(dir / "results" / "shard-1"));
  EXPECT_LE(merge.code, 1) << merge.out;
  const YAML::Node report = YAML::LoadFile((dir / "all" / "report.json").string());
  ASSERT_EQ(report["clips"].size(), 2u);
  std::set<std::string> names;
  for (const YAML::Node& r : report["clips"]) {
    names.insert(r["name"].as<std::string>());
    EXPECT_TRUE(fs::exists(dir / "all" / r["plot"].as<std::string>()));
  }
  EXPECT_EQ(names, (std::set<std::string>{"urban_1_s1", "urban_1_s2"}));
  const fs::path src = MILEPOST_SOURCE_DIR;
  // Resumable: shard 0 again takes its clip from its results and runs nothing.
  const test_tools::ToolRun again = test_tools::run_tool(
      "milepost-benchmark", "run --shard 0/2 --scenarios urban_1 --seeds 1-2 --length-m 80 --work " + test_tools::quoted(dir / "cache") +
                                " --out " + test_tools::quoted(dir / "results" / "shard-0") + " --localizer-config " +
                                test_tools::quoted(src / "launch_configs/demo/lidar_localizer.yaml") + " --eskf-config " +
                                test_tools::quoted(src / "launch_configs/eskf.yaml") + " --control-ekf-config " +
                                test_tools::quoted(src / "launch_configs/control_ekf.yaml"));
  EXPECT_NE(again.out.find("taken from the previous run"), std::string::npos) << again.out;
  EXPECT_EQ(again.out.find("running the pipeline"), std::string::npos) << again.out;
  // With voxel samples: a map of its own beside the cached one, and a run of its own (another key).
  const test_tools::ToolRun samples = test_tools::run_tool(
      "milepost-benchmark", "run --shard 0/2 --scenarios urban_1 --seeds 1-2 --length-m 80 --voxel-samples --work " +
                                test_tools::quoted(dir / "cache") + " --out " + test_tools::quoted(dir / "results" / "shard-0") +
                                " --localizer-config " + test_tools::quoted(src / "launch_configs/demo/lidar_localizer.yaml") +
                                " --eskf-config " + test_tools::quoted(src / "launch_configs/eskf.yaml") + " --control-ekf-config " +
                                test_tools::quoted(src / "launch_configs/control_ekf.yaml"));
  EXPECT_LE(samples.code, 1) << samples.out;
  EXPECT_NE(samples.out.find("running the pipeline"), std::string::npos) << samples.out;
  size_t default_maps = 0, sample_maps = 0;
  for (const auto& e : fs::directory_iterator(dir / "cache" / "clips")) {
    default_maps += fs::exists(e.path() / "map_road_planes" / "map.yaml");
    sample_maps += fs::exists(e.path() / "map" / "map.yaml");
  }
  EXPECT_EQ(default_maps, 2u);
  EXPECT_EQ(sample_maps, 1u);
}

}  // namespace
}  // namespace milepost::evaluation::benchmark
