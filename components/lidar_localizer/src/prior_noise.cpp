#include "milepost/lidar_localizer/prior_noise.hpp"

#include <cmath>

#include "milepost/common/angles.hpp"

namespace milepost::lidar_localizer {

void PriorNoise::describe(config::Schema<PriorNoise>& s) {
  s.field("longitudinal_m", &PriorNoise::longitudinal_m, "std along the heading, m").range(0.0, 5.0);
  s.field("lateral_m", &PriorNoise::lateral_m, "std across the heading, m").range(0.0, 5.0);
  s.field("vertical_m", &PriorNoise::vertical_m, "std of the height, m").range(0.0, 5.0);
  s.field("yaw_deg", &PriorNoise::yaw_deg, "std of the yaw, deg").range(0.0, 5.0);
  s.field("roll_pitch_deg", &PriorNoise::roll_pitch_deg, "std of roll and of pitch, deg").range(0.0, 5.0);
  s.field("seed", &PriorNoise::seed, "seed of the noise");
}

PriorOffset PriorNoiseSource::next() {
  constexpr double kRad = M_PI / 180.0;
  PriorOffset o;
  o.longitudinal = noise_.longitudinal_m * normal_.normal();
  o.lateral = noise_.lateral_m * normal_.normal();
  o.vertical = noise_.vertical_m * normal_.normal();
  o.yaw = noise_.yaw_deg * kRad * normal_.normal();
  o.roll = noise_.roll_pitch_deg * kRad * normal_.normal();
  o.pitch = noise_.roll_pitch_deg * kRad * normal_.normal();
  return o;
}

Prior PriorNoiseSource::apply(const Prior& truth, const PriorOffset& offset) {
  Prior p = truth;
  const Eigen::Vector2d fwd(std::cos(truth.yaw), std::sin(truth.yaw)), left(-fwd.y(), fwd.x());
  p.position.head<2>() += offset.longitudinal * fwd + offset.lateral * left;
  p.position.z() += offset.vertical;
  p.roll += offset.roll;
  p.pitch += offset.pitch;
  p.yaw = wrap_angle(truth.yaw + offset.yaw);
  return p;
}

}  // namespace milepost::lidar_localizer
