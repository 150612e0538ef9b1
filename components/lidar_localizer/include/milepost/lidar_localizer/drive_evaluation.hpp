#pragma once
// Runs the localizer over every scan of a recorded drive with a prior made from ground truth plus
// seeded noise (the stand-in for the ESKF in tests and calibration), and measures its error with
// the conventions of DESIGN.md section 3.
#include "milepost/common/frame_error.hpp"
#include "milepost/lidar_localizer/localizer.hpp"
#include "milepost/lidar_localizer/messages.hpp"
#include "milepost/lidar_localizer/prior_noise.hpp"

#include <functional>
#include <string>
#include <vector>

namespace milepost::lidar_localizer {

struct DriveEvaluationOptions {
  PriorNoise noise;
  size_t max_scans = 0;  // 0 = all
  size_t stride = 1;     // every n-th scan
  double skip_first_s = 0.0;
  // Every scan is localized as a start from GNSS: the wide search, weighed by the prior's noise.
  bool start = false;
  // The prior reports its noise as its uncertainty (the search window widens with it, as with an
  // ESKF's covariance). Off: the prior says nothing of itself, as an ESKF in steady state whose
  // few centimetres never widen the window.
  bool prior_reports_noise = true;
};

// One scan of a recorded drive with its ground truth and the noisy prior it is localized from.
struct DriveScan {
  TimeNs stamp = 0;
  RawScan scan;
  TruthSample truth;
  Prior prior;
  double prior_longitudinal = 0.0, prior_lateral = 0.0, prior_yaw = 0.0;  // the noise drawn, m, m, rad
};

// The scans evaluate_drive localizes (by `stride`, after `skip_first_s`, inside the ground truth,
// at most `max_scans`), each with the prior noise drawn in the same order, so every caller sees
// the same inputs and priors. `on_scan` returns false to stop. Throws std::runtime_error naming the
// file on an unreadable drive.
void for_each_drive_scan(const std::string& drive_mcap, const DriveEvaluationOptions& options,
                         const std::function<bool(DriveScan&)>& on_scan);

// The pose error against the paper's thresholds (common/frame_error.hpp: longitudinal_m,
// lateral_m, vertical_m, yaw_rad and which fail) with what the localizer adds.
struct FrameError : PoseError {
  int64_t stamp_ns = 0;
  double roll = 0.0, pitch = 0.0;                                        // rad (the initial optimization's)
  double prior_longitudinal = 0.0, prior_lateral = 0.0, prior_yaw = 0.0;
  double nees = 0.0;  // over x, y, yaw of the reported covariance
  double std_longitudinal = 0.0, std_lateral = 0.0, std_yaw = 0.0;  // reported, m, m, rad
  Status status = msg::STATUS_LOST;
  Reason reason = Reason::None;
  StageTimes times;
};

struct DriveSummary {
  size_t frames = 0;
  double lateral_rmse = 0.0, longitudinal_rmse = 0.0, yaw_rmse_deg = 0.0;
  double lateral_max = 0.0, longitudinal_max = 0.0, yaw_max_deg = 0.0;
  double vertical_rmse = 0.0, roll_rmse_deg = 0.0, pitch_rmse_deg = 0.0;  // of the initial optimization
  double failed_share = 0.0;  // frames over the thresholds of DESIGN.md section 3
  // Of those, the frames nothing flagged: status OK and an error beyond the reported 3 sigma on an
  // axis over its threshold (the benchmark's integrity).
  double unflagged_failed_share = 0.0;
  double nees_mean = 0.0;     // expected 3
  double nees_ok_mean = 0.0;  // over the frames with status OK (a flat axis reports a wide std): expected 3
  // Per axis, mean of (error / reported std)^2: expected 1 each.
  double nees_longitudinal = 0.0, nees_lateral = 0.0, nees_yaw = 0.0;
  size_t ok = 0, degraded = 0, lost = 0;
  double total_ms_median = 0.0, total_ms_p99 = 0.0;
};

DriveSummary summarize(const std::vector<FrameError>& frames);

// Throws std::runtime_error naming the file on an unreadable drive or map.
std::vector<FrameError> evaluate_drive(const std::string& drive_mcap, const std::string& map_dir,
                                       const LocalizerConfig& config, const DriveEvaluationOptions& options,
                                       const std::function<void(const FrameError&, const LocalizationResult&)>& on_frame = {});

}  // namespace milepost::lidar_localizer
