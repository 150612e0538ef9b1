#pragma once
// The error plot of one clip: lateral, longitudinal and yaw error along the drive (distance, or
// time when the truth carries no odometer), the thresholds as dashed lines, failing frames in red.
#include <string>

#include "milepost/evaluation/report.hpp"

namespace milepost::evaluation {

// Throws std::runtime_error when the file cannot be written.
void write_error_plot(const ClipReport& clip, const EvaluationConfig& config, const std::string& path);

}  // namespace milepost::evaluation
