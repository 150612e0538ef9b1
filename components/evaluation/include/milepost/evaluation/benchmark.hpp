#pragma once
// The catalog benchmark's plan and report (milepost-benchmark): which clips a run covers (scenario
// globs x seeds, split into shards), one clip's result as JSON and back (so shards run on many
// machines merge into one report), and the report with the paper's tables: urban accuracy, the
// typical highway's clip and frame fails with RMSE and max, pass/fail per challenging category,
// and per category NEES, availability and integrity.
#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "milepost/evaluation/clip_metrics.hpp"

namespace milepost::evaluation::benchmark {

struct ClipSpec {
  std::string scenario;  // catalog name, e.g. "highway_3"
  uint64_t seed = 1;

  std::string name() const;      // "highway_3_s1"
  std::string category() const;  // "highway" (clip_category of the scenario)
};

// "1-2" -> {1, 2}; "3" -> {3, 3}. Throws std::invalid_argument on anything else or A > B.
std::pair<uint64_t, uint64_t> parse_seeds(const std::string& text);

struct Shard {
  int index = 0;  // 0 .. count-1
  int count = 1;
};
// "i/N" with 0 <= i < N. Throws std::invalid_argument.
Shard parse_shard(const std::string& text);

// The names matching any of the comma-separated shell globs ("highway_*,urban_1"), in the order
// given. Throws std::invalid_argument when a glob matches nothing.
std::vector<std::string> select_scenarios(const std::vector<std::string>& names, const std::string& globs);

// Every (scenario, seed) in scenario-major order; the shard takes every count-th clip from its
// index on, so shards of one plan are disjoint, cover it, and mix categories.
std::vector<ClipSpec> plan(const std::vector<std::string>& scenarios, std::pair<uint64_t, uint64_t> seeds,
                           const Shard& shard = {});

// The topics a clip is evaluated on, in report order.
inline const std::vector<std::string>& evaluated_topics() {
  static const std::vector<std::string> t = {"lidar_pose", "eskf", "output"};
  return t;
}

struct StageTimes {
  double generate_s = 0.0, map_s = 0.0, offline_s = 0.0, evaluate_s = 0.0;
};

struct ClipResult {
  ClipSpec spec;
  double length_m = 0.0;
  std::string preset, mode;
  std::string run_key;  // what the result depends on (configuration, simulator, length, preset)
  std::map<std::string, ClipMetrics> topics;  // by evaluated_topics() name
  StageTimes times;
  double localizer_ms_per_scan = 0.0;
  std::string plot;  // the output topic's error plot, relative to the report directory

  bool passed() const;  // on /localization/output
};

std::string to_json(const ClipResult& r);
// Throws InputError naming `file` on malformed input.
ClipResult clip_result_from_json(const std::string& text, const std::string& file);

struct ReportInfo {
  std::string title = "milepost benchmark";
  std::string command;  // how it was run
  Thresholds thresholds;
};

// Pooled over clips: RMSE over all frames, max over all, shares over all frames.
struct Pooled {
  uint64_t clips = 0, passed = 0, frames = 0, failed_frames = 0;
  double lateral_rmse = 0.0, longitudinal_rmse = 0.0, yaw_rmse_deg = 0.0;
  double lateral_max = 0.0, longitudinal_max = 0.0, yaw_max_deg = 0.0;
  double nees_normalized = 0.0;  // frame-weighted mean NEES / dof (1 when consistent)
  double availability = 0.0;
  IntegrityMetrics integrity;
};
Pooled pool(const std::vector<ClipResult>& results, const std::string& topic, const std::string& category = "");

std::string report_markdown(const std::vector<ClipResult>& results, const ReportInfo& info);
std::string report_json(const std::vector<ClipResult>& results, const ReportInfo& info);

}  // namespace milepost::evaluation::benchmark
