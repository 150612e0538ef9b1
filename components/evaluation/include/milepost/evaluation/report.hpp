#pragma once
// What milepost-eval prints and writes: the one-clip table, the per-clip summary table with the
// totals (clips passed / total, as the paper's tables count them) and the JSON of every metric.
#include <string>
#include <vector>

#include "milepost/evaluation/clip_metrics.hpp"

namespace milepost::evaluation {

struct ClipReport {
  std::string name;
  std::string truth_file;
  std::string truth_topic;
  std::string estimate_file;
  std::string estimate_topic;
  EstimateType estimate_type = EstimateType::LocalizationOutput;
  ClipEvaluation evaluation;
};

// metric | value | threshold | result, ending with the clip's PASS / FAIL line.
std::string clip_table(const ClipReport& clip, const EvaluationConfig& config);
// The catalog category of a clip name: the text before the first '_' ("highway_3" -> "highway",
// "repavement_dots_to_paint_1" -> "repavement"); the whole name when it has none.
std::string clip_category(const std::string& name);

// One row per clip, then "clips passed: N / M" and, for several categories, the count per category.
std::string summary_table(const std::vector<ClipReport>& clips, const EvaluationConfig& config);
// {"thresholds": ..., "clips": [...], "totals": {..., "categories": {...}}}; non-finite numbers as null.
std::string to_json(const std::vector<ClipReport>& clips, const EvaluationConfig& config);
// One line per evaluated frame with a header: time and distance, the errors along the truth's axes,
// the reported standard deviations (0 where none is reported), status, NEES with its dof, and
// whether the frame fails and whether it was flagged (FrameError::flagged). Angles in degrees.
std::string frames_csv(const ClipReport& clip);

}  // namespace milepost::evaluation
