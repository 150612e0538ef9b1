#pragma once
// A clip's metrics as JSON (the object milepost-eval writes per clip) and back.
#include <yaml-cpp/yaml.h>

#include "milepost/common/json_writer.hpp"
#include "milepost/evaluation/clip_metrics.hpp"

namespace milepost::evaluation {

void write_metrics(text::JsonWriter& j, const ClipMetrics& m);
// {"lateral_m", "longitudinal_m", "yaw_deg"}
void write_thresholds(text::JsonWriter& j, const Thresholds& t);
// Reads what write_metrics wrote (JSON is read as YAML); null numbers come back as NaN. Throws
// InputError naming `where` on a missing key.
ClipMetrics read_metrics(const YAML::Node& node, const std::string& where);

}  // namespace milepost::evaluation
