// IMU and GNSS from the true motion. The IMU reads the truth's own derivatives (computed by the
// truck simulator from its 1 kHz pose), so strapdown integration of a noise-free IMU returns the
// recorded trajectory; the noise model is white noise plus a bias random walk per axis.
#include <stdexcept>
#include "milepost/sim/sensors.hpp"

#include <GeographicLib/UTMUPS.hpp>
#include <algorithm>
#include <cmath>

#include "milepost/common/noise.hpp"
#include "milepost/sim/truck.hpp"

namespace milepost::sim {
namespace {

constexpr double kGravity = 9.80665;

Eigen::Vector3d normal3(GaussianNoise& noise, double sigma) {
  const double x = noise.normal(sigma), y = noise.normal(sigma), z = noise.normal(sigma);
  return {x, y, z};
}

TimeNs period_ns(double rate_hz) {
  return std::max<TimeNs>(1, static_cast<TimeNs>(std::llround(1e9 / std::max(rate_hz, 1e-9))));
}

bool in_outage(const GnssSpec& spec, double t_s) {
  for (const auto& [a, b] : spec.outages) {
    if (t_s >= a && t_s <= b) return true;
  }
  return false;
}

}  // namespace

std::vector<ImuSample> simulate_imu(const std::vector<TruthState>& truth, const ImuSpec& spec, uint64_t seed) {
  std::vector<ImuSample> out;
  if (truth.empty() || spec.rate_hz <= 0.0) return out;
  GaussianNoise noise(seed ^ 0x1a2b3c4d5e6f7081ULL);
  const TimeNs period = period_ns(spec.rate_hz);
  const double dt = static_cast<double>(period) * 1e-9;
  Eigen::Vector3d gyro_bias = normal3(noise, spec.gyro_bias_init);
  Eigen::Vector3d accel_bias = normal3(noise, spec.accel_bias_init);
  const Eigen::Vector3d up_g(0.0, 0.0, kGravity);  // -g_world
  out.reserve(static_cast<size_t>((truth.back().t - truth.front().t) / period + 1));
  for (TimeNs t = truth.front().t; t <= truth.back().t; t += period) {
    const TruthState s = interpolate(truth, t);
    ImuSample m;
    m.t = t;
    m.gyro_bias = gyro_bias;
    m.accel_bias = accel_bias;
    m.angular_velocity = s.angular_velocity_body + gyro_bias + normal3(noise, spec.gyro_noise);
    // Specific force f = R^T (a_world - g_world): level and unaccelerated it reads +g on z.
    m.specific_force = s.acceleration_body + s.orientation.conjugate() * up_g + accel_bias +
                       normal3(noise, spec.accel_noise);
    out.push_back(m);
    gyro_bias += normal3(noise, spec.gyro_bias_walk * std::sqrt(dt));
    accel_bias += normal3(noise, spec.accel_bias_walk * std::sqrt(dt));
  }
  return out;
}

std::vector<GnssSample> simulate_gnss(const std::vector<TruthState>& truth, const GnssSpec& spec, uint64_t seed) {
  std::vector<GnssSample> out;
  if (truth.empty() || spec.rate_hz <= 0.0) return out;
  GaussianNoise noise(seed ^ 0x0f1e2d3c4b5a6978ULL);
  const TimeNs period = period_ns(spec.rate_hz);
  const TimeNs t0 = truth.front().t;
  for (TimeNs t = t0; t <= truth.back().t; t += period) {
    const TruthState s = interpolate(truth, t);
    // The noise is drawn for every epoch, fix or not, so an outage does not shift the stream.
    const double ne = noise.normal(spec.horizontal_noise_m);
    const double nn = noise.normal(spec.horizontal_noise_m);
    const double nu = noise.normal(spec.vertical_noise_m);
    GnssSample g;
    g.t = t;
    g.horizontal_sigma = spec.horizontal_noise_m;
    g.vertical_sigma = spec.vertical_noise_m;
    if (in_outage(spec, static_cast<double>(t - t0) * 1e-9)) {
      g.fix = false;
      out.push_back(g);
      continue;
    }
    g.easting = s.position.x() + ne;
    g.northing = s.position.y() + nn;
    g.altitude = s.position.z() + nu;
    try {
      GeographicLib::UTMUPS::Reverse(spec.utm_zone, true, g.easting, g.northing, g.latitude, g.longitude);
    } catch (const GeographicLib::GeographicErr&) {
      // A position outside the zone's valid range cannot be a fix.
      g = GnssSample{};
      g.t = t;
      g.fix = false;
      g.horizontal_sigma = spec.horizontal_noise_m;
      g.vertical_sigma = spec.vertical_noise_m;
    }
    out.push_back(g);
  }
  return out;
}

ImuSpec ImuSpec::grade(const std::string& name) {
  ImuSpec s;
  if (name == "tactical") return s;
  if (name == "navigation") {
    s.gyro_noise = 5e-5;
    s.accel_noise = 0.005;
    s.gyro_bias_walk = 2e-7;
    s.accel_bias_walk = 5e-5;
    s.gyro_bias_init = 2e-5;
    s.accel_bias_init = 0.002;
    return s;
  }
  if (name == "automotive") {
    s.gyro_noise = 0.002;
    s.accel_noise = 0.05;
    s.gyro_bias_walk = 2e-5;
    s.accel_bias_walk = 1e-3;
    s.gyro_bias_init = 0.002;
    s.accel_bias_init = 0.05;
    return s;
  }
  throw std::invalid_argument("IMU grade '" + name + "': allowed navigation, tactical, automotive");
}

}  // namespace milepost::sim
