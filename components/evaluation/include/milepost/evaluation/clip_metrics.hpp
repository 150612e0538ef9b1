#pragma once
// The paper's evaluation of one clip (DESIGN.md section 3): per-frame errors
// e = R_gt^T (p_est - p_gt) (e.x longitudinal, e.y lateral, e.z vertical) and the wrapped heading
// difference; a frame fails when |lateral| > 0.20 m, |longitudinal| > 0.50 m or |yaw| > 0.30 deg;
// a clip fails when any of its frames fails. Beside the pass/fail: RMSE and max |error| per axis,
// the NEES of the reported covariance, availability and status counts.
#include <cmath>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "milepost/common/angles.hpp"
#include "milepost/common/config.hpp"
#include "milepost/common/frame_error.hpp"
#include "milepost/evaluation/estimate.hpp"
#include "milepost/evaluation/truth.hpp"

namespace milepost::evaluation {

inline constexpr double kDegPerRad = 180.0 / M_PI;

// Bad or unusable input (missing topic, wrong type, no overlap with the truth): the tool's exit 2.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

using milepost::Thresholds;  // the paper's (common/frame_error.hpp)

struct EvaluationConfig {
  Thresholds thresholds;
  // Truth samples further apart than this are not interpolated between (100 Hz truth: 0.01 s).
  double max_truth_gap_s = 0.5;
  // Probability of the per-frame NEES bound (the chi-square quantile over the frame's dof).
  double nees_confidence = 0.95;
  // Score from the first estimate with status OK on: a pipeline's start-up (the ESKF before its
  // first LiDAR pose) is not its localization. The skipped estimates are counted.
  bool from_first_ok = false;

  static void describe(config::Schema<EvaluationConfig>& s);
};

using milepost::wrap_angle;  // to (-pi, pi]
using milepost::yaw_of;      // heading counter-clockwise from east of the body x axis

// The pose error (longitudinal_m, lateral_m, vertical_m, yaw_rad and which fail) with what the
// evaluation adds: when and where, the status, the NEES and the reported standard deviations.
struct FrameError : PoseError {
  TimeNs stamp = 0;
  double time_s = 0.0;      // since the first truth sample
  double distance_m = 0.0;  // truth odometer at the stamp
  msg::LocalizationStatus status = msg::STATUS_OK;
  // NEES over the reported dimensions of x / y / yaw; dof 0 when none or not positive definite.
  double nees = 0.0;
  int nees_dof = 0;
  // The reported standard deviations along the truth's body axes (0 where none is reported).
  double sigma_longitudinal_m = 0.0;
  double sigma_lateral_m = 0.0;
  double sigma_yaw_rad = 0.0;

  // Integrity: the estimate said it might be wrong, by its status (DEGRADED or LOST) or by a
  // 3-sigma that covers its error on every axis over its threshold.
  bool flagged() const;
};

// The error of one estimate against the truth at the same stamp.
FrameError frame_error(const TruthSample& truth, const EstimateSample& estimate, const Thresholds& thresholds);

struct AxisMetrics {
  double rmse = 0.0;
  double max_abs = 0.0;
  double mean = 0.0;
  uint64_t failed = 0;  // frames over this axis' threshold
};

struct NeesMetrics {
  uint64_t frames = 0;   // frames with a usable covariance
  uint64_t skipped = 0;  // frames without one
  double mean = 0.0;
  double expected = 0.0;  // mean dof: a consistent estimator's mean NEES
  double normalized_mean = 0.0;  // mean of NEES / dof; 1 when consistent
  double confidence = 0.95;
  double within_bound_share = 0.0;  // share of frames with NEES <= chi-square quantile(confidence, dof)
};

struct StatusCounts {
  uint64_t ok = 0;
  uint64_t degraded = 0;
  uint64_t lost = 0;
};

// The share of failed frames the estimate flagged (FrameError::flagged; target >= 99 %) and of good
// frames it flagged by its status (false alarms; target <= 5 %).
struct IntegrityMetrics {
  uint64_t failed = 0, failed_flagged = 0;
  uint64_t good = 0, good_flagged = 0;
  double failed_flagged_share() const { return failed ? static_cast<double>(failed_flagged) / failed : 1.0; }
  double good_flagged_share() const { return good ? static_cast<double>(good_flagged) / good : 0.0; }
};

struct ClipMetrics {
  uint64_t estimates = 0;       // estimate messages read
  uint64_t frames = 0;          // evaluated
  uint64_t outside_truth = 0;   // stamps before or after the truth
  uint64_t in_truth_gap = 0;    // stamps inside a truth gap
  uint64_t rejected = 0;        // duplicate stamps, non-finite values
  uint64_t before_first_ok = 0; // with from_first_ok: estimates before the first OK one
  uint64_t failed_frames = 0;
  double fail_percent = 0.0;
  AxisMetrics lateral, longitudinal, vertical;  // m
  AxisMetrics yaw;                              // deg
  NeesMetrics nees;
  IntegrityMetrics integrity;
  StatusCounts status;        // over the evaluated frames
  double availability = 0.0;  // share of frames with status OK
  double distance_m = 0.0;    // truth odometer from the first to the last frame
  double duration_s = 0.0;    // first to last frame
  bool passed = false;
};

struct ClipEvaluation {
  ClipMetrics metrics;
  std::vector<FrameError> frames;  // in stamp order
};

// Throws InputError when no estimate falls within the truth.
ClipEvaluation evaluate_clip(const TruthTrajectory& truth, std::vector<EstimateSample> estimates,
                             const EvaluationConfig& config);

}  // namespace milepost::evaluation
