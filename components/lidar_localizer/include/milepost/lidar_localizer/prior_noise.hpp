#pragma once
// The ground-truth prior: the truth plus seeded noise, the stand-in for an ESKF's prior where no
// ESKF runs (milepost-lidar-localizer with prior_source ground_truth, the drive evaluation of
// tests and milepost-localize --drive). One noise, one set of defaults, one order of draws.
#include <cstdint>

#include "milepost/common/config.hpp"
#include "milepost/common/noise.hpp"
#include "milepost/lidar_localizer/localizer.hpp"

namespace milepost::lidar_localizer {

struct PriorNoise {
  double longitudinal_m = 0.3;  // standard deviations, along the truth's heading and across it
  double lateral_m = 0.2;
  double vertical_m = 0.1;
  double yaw_deg = 0.2;
  double roll_pitch_deg = 0.1;
  uint64_t seed = 7;

  static void describe(config::Schema<PriorNoise>& s);
};

// One draw of the noise: m, m, m, rad, rad, rad.
struct PriorOffset {
  double longitudinal = 0.0, lateral = 0.0, vertical = 0.0;
  double yaw = 0.0, roll = 0.0, pitch = 0.0;
};

class PriorNoiseSource {
 public:
  explicit PriorNoiseSource(const PriorNoise& noise) : noise_(noise), normal_(noise.seed) {}
  // The next draw, six normals in a fixed order whatever the standard deviations.
  PriorOffset next();
  // `truth` (a prior at the true pose) moved by `offset`: horizontally along and across its yaw.
  static Prior apply(const Prior& truth, const PriorOffset& offset);

 private:
  PriorNoise noise_;
  GaussianNoise normal_;
};

}  // namespace milepost::lidar_localizer
