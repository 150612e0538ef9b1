// The true truck, its driver, the IMU and the GNSS, on simple roads written here (a straight line,
// a constant-radius arc, an S-curve with grade and bank), independent of the real road model.
#include <gtest/gtest.h>

#include <GeographicLib/UTMUPS.hpp>
#include <chrono>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "milepost/sim/sensors.hpp"
#include "milepost/sim/truck.hpp"

namespace milepost::sim {
namespace {

constexpr double kLaneWidth = 3.66;
constexpr double kG = 9.80665;
const Eigen::Vector3d kUtmOrigin(620000.0, 3460000.0, 150.0);

// A road made of arcs and straights (curvature per metre of surface arc length), a constant
// grade and a constant bank; s is the arc length along the surface.
class ArcChainPath : public LanePath {
 public:
  struct Piece {
    double length;
    double curvature;
  };
  ArcChainPath(std::vector<Piece> pieces, double grade = 0.0, double bank = 0.0, double heading = 0.3)
      : pieces_(std::move(pieces)), grade_(grade), bank_(bank) {
    Start st{0.0, kUtmOrigin, heading};
    for (const Piece& p : pieces_) {
      starts_.push_back(st);
      const RoadFrame f = along(starts_.size() - 1, p.length);
      st = Start{st.s + p.length, f.position, f.heading};
      length_ = st.s;
    }
  }
  double length() const override { return length_; }
  int lane_count() const override { return 3; }
  double lane_center(int lane) const override { return (lane + 0.5) * kLaneWidth; }

  RoadFrame frame_at(double s, double lateral) const override {
    s = std::clamp(s, 0.0, length_);
    size_t i = 0;
    while (i + 1 < starts_.size() && s >= starts_[i + 1].s) ++i;
    RoadFrame f = along(i, s - starts_[i].s);
    const Eigen::Vector3d t = tangent(f.heading);
    const Eigen::Vector3d n_h(-std::sin(f.heading), std::cos(f.heading), 0.0);
    const Eigen::Vector3d n = std::cos(bank_) * n_h + std::sin(bank_) * t.cross(n_h);
    f.position += lateral * n;
    return f;
  }

  RoadCoord project(double x, double y) const override {
    const Eigen::Vector2d q(x, y);
    double best_s = 0.0, best = 1e300;
    for (double s = 0.0; s <= length_; s += 2.0) {
      const double dist = (frame_at(s, 0.0).position.head<2>() - q).squaredNorm();
      if (dist < best) best = dist, best_s = s;
    }
    double s = best_s;
    for (int it = 0; it < 20; ++it) {  // Newton on the along-track offset
      const RoadFrame f = frame_at(s, 0.0);
      const Eigen::Vector2d t(std::cos(f.heading), std::sin(f.heading));
      const double step = t.dot(q - f.position.head<2>()) / std::cos(std::atan(grade_));
      s += step;
      if (std::abs(step) < 1e-9) break;
    }
    const RoadFrame f = frame_at(s, 0.0);
    const Eigen::Vector2d n(-std::sin(f.heading), std::cos(f.heading));
    return {s, n.dot(q - f.position.head<2>()) / std::cos(bank_)};
  }

 private:
  struct Start {
    double s;
    Eigen::Vector3d position;
    double heading;
  };
  Eigen::Vector3d tangent(double heading) const {
    const double c = 1.0 / std::sqrt(1.0 + grade_ * grade_);
    return {c * std::cos(heading), c * std::sin(heading), c * grade_};
  }
  RoadFrame along(size_t i, double u) const {
    const Start& st = starts_[i];
    const double k = pieces_[i].curvature;
    const double c = 1.0 / std::sqrt(1.0 + grade_ * grade_);
    RoadFrame f;
    f.heading = st.heading + k * u;
    if (std::abs(k) < 1e-12) {
      f.position = st.position + u * tangent(st.heading);
    } else {
      f.position = st.position + Eigen::Vector3d(c * (std::sin(f.heading) - std::sin(st.heading)) / k,
                                                 c * (std::cos(st.heading) - std::cos(f.heading)) / k,
                                                 c * grade_ * u);
    }
    f.curvature = k;
    f.grade = grade_;
    f.superelevation = bank_;
    return f;
  }
  std::vector<Piece> pieces_;
  std::vector<Start> starts_;
  double length_ = 0.0;
  double grade_, bank_;
};

ArcChainPath straight(double length, double grade = 0.0) { return ArcChainPath({{length, 0.0}}, grade); }
ArcChainPath arc(double length, double radius, double bank) { return ArcChainPath({{length, 1.0 / radius}}, 0.0, bank); }
ArcChainPath s_curve() {
  return ArcChainPath({{200.0, 0.0}, {500.0, 1.0 / 700.0}, {500.0, -1.0 / 700.0}, {900.0, 0.0}}, 0.02, -0.02);
}

DriveSpec spec_at(double speed, double end_s, uint64_t seed = 1) {
  DriveSpec spec;
  spec.speed_mps = speed;
  spec.end_s = end_s;
  spec.seed = seed;
  return spec;
}

double lateral_offset(const LanePath& path, const TruthState& s) {
  return path.project(s.position.x(), s.position.y()).d;
}

double speed(const TruthState& s) { return s.velocity_body.head<2>().norm(); }

std::string bytes_of(const DriveLog& log) {
  std::string b;
  auto add = [&b](const void* p, size_t n) { b.append(static_cast<const char*>(p), n); };
  for (const TruthState& s : log.truth) {
    add(&s.t, sizeof s.t);
    add(s.position.data(), 24);
    add(s.orientation.coeffs().data(), 32);
    add(s.velocity_body.data(), 24);
    add(s.angular_velocity_body.data(), 24);
    add(s.acceleration_body.data(), 24);
    add(&s.steering_angle, 8);
    add(&s.odometer, 8);
    add(&s.s, 8);
  }
  for (const CommandSample& c : log.commands) {
    add(&c.t, sizeof c.t);
    add(&c.steering_command, 8);
    add(&c.acceleration_command, 8);
    add(&c.measured_speed, 8);
    add(&c.measured_steering_angle, 8);
  }
  return b;
}

std::string bytes_of(const std::vector<ImuSample>& imu) {
  std::string b;
  for (const ImuSample& m : imu) {
    b.append(reinterpret_cast<const char*>(&m.t), 8);
    b.append(reinterpret_cast<const char*>(m.angular_velocity.data()), 24);
    b.append(reinterpret_cast<const char*>(m.specific_force.data()), 24);
  }
  return b;
}

std::string bytes_of(const std::vector<GnssSample>& gnss) {
  std::string b;
  for (const GnssSample& g : gnss) {
    b.append(reinterpret_cast<const char*>(&g.t), 8);
    b.append(reinterpret_cast<const char*>(&g.latitude), 8);
    b.append(reinterpret_cast<const char*>(&g.longitude), 8);
    b.append(reinterpret_cast<const char*>(&g.altitude), 8);
  }
  return b;
}

// Strapdown integration with the trapezoidal rule: the reference the IMU must integrate back to.
struct StrapdownResult {
  double max_error = 0.0;
  Eigen::Vector3d final_error = Eigen::Vector3d::Zero();
};
StrapdownResult strapdown(const std::vector<TruthState>& truth, const std::vector<ImuSample>& imu,
                          bool remove_bias) {
  const Eigen::Vector3d g(0.0, 0.0, -kG);
  Eigen::Matrix3d r = truth.front().orientation.toRotationMatrix();
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Eigen::Vector3d v = r * truth.front().velocity_body;
  const Eigen::Vector3d p0 = truth.front().position;
  auto w_of = [&](size_t k) { return Eigen::Vector3d(imu[k].angular_velocity - (remove_bias ? imu[k].gyro_bias : Eigen::Vector3d::Zero())); };
  auto f_of = [&](size_t k) { return Eigen::Vector3d(imu[k].specific_force - (remove_bias ? imu[k].accel_bias : Eigen::Vector3d::Zero())); };
  StrapdownResult res;
  for (size_t k = 0; k + 1 < imu.size(); ++k) {
    const double dt = static_cast<double>(imu[k + 1].t - imu[k].t) * 1e-9;
    const Eigen::Vector3d a0 = r * f_of(k) + g;
    const Eigen::Vector3d w = 0.5 * (w_of(k) + w_of(k + 1)) * dt;
    const Eigen::Matrix3d r1 =
        r * (w.norm() > 0 ? Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix() : Eigen::Matrix3d::Identity());
    const Eigen::Vector3d a1 = r1 * f_of(k + 1) + g;
    p += v * dt + (2.0 * a0 + a1) * dt * dt / 6.0;
    v += 0.5 * (a0 + a1) * dt;
    r = r1;
    const Eigen::Vector3d e = p - (interpolate(truth, imu[k + 1].t).position - p0);
    res.max_error = std::max(res.max_error, e.norm());
    res.final_error = e;
  }
  return res;
}

ImuSpec noise_free_imu() {
  ImuSpec s;
  s.gyro_noise = s.accel_noise = s.gyro_bias_walk = s.accel_bias_walk = s.gyro_bias_init = s.accel_bias_init = 0.0;
  return s;
}

TEST(Truck, SameSeedGivesSameBytesDifferentSeedDiffers) {
  const ArcChainPath path = s_curve();
  const TruckParams truck;
  const DriveLog a = simulate_drive(path, truck, spec_at(30.0, 800.0, 7));
  const DriveLog b = simulate_drive(path, truck, spec_at(30.0, 800.0, 7));
  const DriveLog c = simulate_drive(path, truck, spec_at(30.0, 800.0, 8));
  ASSERT_FALSE(a.truth.empty());
  EXPECT_EQ(bytes_of(a), bytes_of(b));
  EXPECT_NE(bytes_of(a), bytes_of(c));
  const ImuSpec imu;
  EXPECT_EQ(bytes_of(simulate_imu(a.truth, imu, 3)), bytes_of(simulate_imu(a.truth, imu, 3)));
  EXPECT_NE(bytes_of(simulate_imu(a.truth, imu, 3)), bytes_of(simulate_imu(a.truth, imu, 4)));
  GnssSpec gnss;
  gnss.rate_hz = 10.0;
  EXPECT_EQ(bytes_of(simulate_gnss(a.truth, gnss, 3)), bytes_of(simulate_gnss(a.truth, gnss, 3)));
  EXPECT_NE(bytes_of(simulate_gnss(a.truth, gnss, 3)), bytes_of(simulate_gnss(a.truth, gnss, 4)));
}

TEST(Truck, RecordsTruthAt100HzAndCommandsAt50Hz) {
  const ArcChainPath path = straight(1200.0);
  const DriveLog log = simulate_drive(path, TruckParams{}, spec_at(30.0, 600.0));
  ASSERT_GT(log.truth.size(), 100u);
  ASSERT_GT(log.commands.size(), 50u);
  for (size_t i = 1; i < log.truth.size(); ++i) ASSERT_EQ(log.truth[i].t - log.truth[i - 1].t, 10000000);
  for (size_t i = 1; i < log.commands.size(); ++i) ASSERT_EQ(log.commands[i].t - log.commands[i - 1].t, 20000000);
  EXPECT_EQ(log.truth.front().t, DriveSpec{}.start_time);
  EXPECT_NEAR(log.truth.back().s, 600.0, 1.0);
  EXPECT_NEAR(log.truth.back().odometer - log.truth.front().odometer, log.truth.back().s - log.truth.front().s, 0.5);
  const double t_s = static_cast<double>(log.truth.back().t - log.truth.front().t) * 1e-9;
  EXPECT_NEAR(t_s, 600.0 / 30.0, 0.5);
}

void expect_lane_and_speed_kept(const LanePath& path, const DriveLog& log, double target, double max_rms) {
  double sum_e2 = 0.0, sum_v = 0.0, max_dv = 0.0;
  for (const TruthState& s : log.truth) {
    const double e = lateral_offset(path, s) - path.lane_center(0);
    sum_e2 += e * e;
    sum_v += speed(s);
    max_dv = std::max(max_dv, std::abs(speed(s) - target));
  }
  const double n = static_cast<double>(log.truth.size());
  EXPECT_LT(std::sqrt(sum_e2 / n), max_rms);
  EXPECT_NEAR(sum_v / n, target, 0.3);
  EXPECT_LT(max_dv, 1.0);
}

TEST(Truck, FollowsStraightLaneAtTargetSpeed) {
  const ArcChainPath path = straight(2000.0);
  expect_lane_and_speed_kept(path, simulate_drive(path, TruckParams{}, spec_at(30.0, 1900.0)), 30.0, 0.3);
  expect_lane_and_speed_kept(path, simulate_drive(path, TruckParams{}, spec_at(120.0 / 3.6, 1900.0)), 120.0 / 3.6, 0.3);
}

TEST(Truck, FollowsBankedArcAt120KmH) {
  const ArcChainPath path = arc(2000.0, 1000.0, -0.03);
  expect_lane_and_speed_kept(path, simulate_drive(path, TruckParams{}, spec_at(120.0 / 3.6, 1900.0)), 120.0 / 3.6, 0.3);
  expect_lane_and_speed_kept(path, simulate_drive(path, TruckParams{}, spec_at(20.0, 1000.0)), 20.0, 0.3);
}

TEST(Truck, FollowsSCurveWithGradeAndBank) {
  const ArcChainPath path = s_curve();
  expect_lane_and_speed_kept(path, simulate_drive(path, TruckParams{}, spec_at(30.0, 2000.0)), 30.0, 0.3);
}

TEST(Truck, TargetSpeedIsCappedAt120KmH) {
  const ArcChainPath path = straight(2000.0);
  const DriveLog log = simulate_drive(path, TruckParams{}, spec_at(40.0, 1500.0));
  for (const TruthState& s : log.truth) ASSERT_LT(speed(s), 120.0 / 3.6 + 1.0);
  EXPECT_NEAR(speed(log.truth[log.truth.size() / 2]), 120.0 / 3.6, 1.0);
}

TEST(Truck, LaneChangeEndsInNewLane) {
  const ArcChainPath path = straight(2000.0);
  DriveSpec spec = spec_at(30.0, 1000.0);
  spec.lane_changes = {{300.0, 1}, {700.0, 0}};
  const DriveLog log = simulate_drive(path, TruckParams{}, spec);
  double t_leave = -1, t_arrive = -1;
  for (const TruthState& s : log.truth) {
    const double d = lateral_offset(path, s);
    const double t = static_cast<double>(s.t) * 1e-9;
    if (s.s < 300.0) {
      EXPECT_NEAR(d, path.lane_center(0), 0.15);
    }
    if (s.s > 300.0 + 30.0 * 4.0 + 30.0 && s.s < 700.0) {
      EXPECT_NEAR(d, path.lane_center(1), 0.15);
    }
    if (s.s > 700.0 + 30.0 * 4.0 + 30.0) {
      EXPECT_NEAR(d, path.lane_center(0), 0.15);
    }
    if (s.s < 700.0) {
      if (t_leave < 0 && d > path.lane_center(0) + 0.2) t_leave = t;
      if (t_arrive < 0 && d > path.lane_center(1) - 0.2) t_arrive = t;
    }
  }
  ASSERT_GT(t_leave, 0);
  ASSERT_GT(t_arrive, 0);
  EXPECT_GT(t_arrive - t_leave, 2.0);  // smooth, not a jump
  EXPECT_LT(t_arrive - t_leave, 6.0);
}

double mean_accel_command(const DriveLog& log) {
  double sum = 0;
  size_t n = 0;
  for (size_t i = log.commands.size() / 4; i < log.commands.size(); ++i, ++n) sum += log.commands[i].acceleration_command;
  return sum / static_cast<double>(n);
}

TEST(Truck, UphillNeedsMoreAccelerationCommand) {
  const ArcChainPath flat = straight(2000.0, 0.0);
  const ArcChainPath uphill = straight(2000.0, 0.03);
  const DriveLog a = simulate_drive(flat, TruckParams{}, spec_at(25.0, 1500.0));
  const DriveLog b = simulate_drive(uphill, TruckParams{}, spec_at(25.0, 1500.0));
  // The grade's share of gravity along the road is g sin(atan 0.03) = 0.294 m/s^2.
  EXPECT_NEAR(mean_accel_command(b) - mean_accel_command(a), kG * std::sin(std::atan(0.03)), 0.05);
  // On the flat the command holds aerodynamic drag and rolling resistance: positive.
  EXPECT_GT(mean_accel_command(a), 0.05);
  expect_lane_and_speed_kept(uphill, b, 25.0, 0.3);
}

// Lag (in command periods) of the peak of the cross-correlation of the increments of command and
// measured angle: the increments make the jitter the dominant, nearly white, excitation.
int steering_lag_samples(const DriveLog& log, int max_lag) {
  std::vector<double> dc, dm;
  for (size_t i = 1; i < log.commands.size(); ++i) {
    dc.push_back(log.commands[i].steering_command - log.commands[i - 1].steering_command);
    dm.push_back(log.commands[i].measured_steering_angle - log.commands[i - 1].measured_steering_angle);
  }
  int best = 0;
  double best_c = -1e300;
  for (int lag = 0; lag <= max_lag; ++lag) {
    double c = 0;
    for (size_t i = 0; i + static_cast<size_t>(lag) < dc.size(); ++i) c += dc[i] * dm[i + static_cast<size_t>(lag)];
    if (c > best_c) best_c = c, best = lag;
  }
  return best;
}

TEST(Truck, MeasuredSteeringLagsTheCommandByAtLeastTheDeadTime) {
  const ArcChainPath path = s_curve();
  DriveSpec spec = spec_at(30.0, 2000.0);
  spec.steering_jitter_rad = 0.003;
  TruckParams truck;
  const int lag = steering_lag_samples(simulate_drive(path, truck, spec), 25);
  EXPECT_GE(lag * 0.02, truck.steering_delay_s - 1e-9);
  EXPECT_LE(lag * 0.02, truck.steering_delay_s + truck.steering_lag_s);
  // A longer dead time moves the peak with it.
  truck.steering_delay_s = 0.2;
  const int lag2 = steering_lag_samples(simulate_drive(path, truck, spec), 25);
  EXPECT_GE(lag2 * 0.02, 0.2 - 1e-9);
  EXPECT_GT(lag2, lag);
}

TEST(Truck, YawRateShowsUndersteerUnlikeTheKinematicModel) {
  const double radius = 800.0, v = 30.0;
  const ArcChainPath path = arc(1500.0, radius, 0.0);
  const TruckParams truck;
  const DriveLog log = simulate_drive(path, truck, spec_at(v, 1400.0));
  double sum_r = 0, sum_kin = 0;
  for (const TruthState& s : log.truth) {
    sum_r += s.angular_velocity_body.z();
    sum_kin += speed(s) * std::tan(s.steering_angle) / truck.wheelbase_m;
  }
  const double n = static_cast<double>(log.truth.size());
  EXPECT_NEAR(sum_r / n, v / radius, 0.002);
  // Steady-state linear bicycle: r = v delta / (L + K v^2), K the understeer gradient.
  const double b = truck.wheelbase_m - truck.cg_to_front_m;
  const double k = truck.mass_kg / truck.wheelbase_m * (b / truck.cornering_front - truck.cg_to_front_m / truck.cornering_rear);
  const double ratio = (sum_r / n) / (sum_kin / n);
  EXPECT_NEAR(ratio, truck.wheelbase_m / (truck.wheelbase_m + k * v * v), 0.03);
  EXPECT_LT(ratio, 0.5);
}

TEST(Imu, NoiseFreeStrapdownReproducesTheTrajectory) {
  const ArcChainPath path = s_curve();
  DriveSpec spec = spec_at(30.0, 2000.0);
  spec.lane_changes = {{900.0, 1}};
  const DriveLog log = simulate_drive(path, TruckParams{}, spec);
  const auto imu = simulate_imu(log.truth, noise_free_imu(), 1);
  ASSERT_GE(static_cast<double>(imu.back().t - imu.front().t) * 1e-9, 60.0);
  ASSERT_EQ(imu.size(), log.truth.size());
  const StrapdownResult r = strapdown(log.truth, imu, false);
  // The road's curvature steps (no clothoids here) step the lane's vertical slope too; the truth's
  // derivatives are built so that even those kinks integrate back exactly. Sub-millimetre is
  // expected; 5 cm still leaves room for the integrator's own truncation error.
  std::printf("noise-free strapdown over %.1f s: max error %.4f m\n",
              static_cast<double>(imu.back().t - imu.front().t) * 1e-9, r.max_error);
  EXPECT_LT(r.max_error, 0.05);
}

TEST(Imu, DefaultNoiseDriftMatchesItsPrediction) {
  const ArcChainPath path = s_curve();
  const DriveLog log = simulate_drive(path, TruckParams{}, spec_at(30.0, 2000.0));
  const ImuSpec spec;
  const double dt = 1.0 / spec.rate_hz;
  const double t_end = static_cast<double>(log.truth.back().t - log.truth.front().t) * 1e-9;
  // With the (known) biases removed only white noise is left. Per axis, accelerometer white noise
  // q_a = sigma_a^2 dt double-integrates to q_a T^3 / 3; gyro white noise q_g = sigma_g^2 dt is a
  // tilt random walk that leaks gravity into the horizontal axes, g^2 q_g T^5 / 20.
  const double qa = spec.accel_noise * spec.accel_noise * dt;
  const double qg = spec.gyro_noise * spec.gyro_noise * dt;
  const double var_h = qa * std::pow(t_end, 3) / 3.0 + kG * kG * qg * std::pow(t_end, 5) / 20.0;
  const double var_v = qa * std::pow(t_end, 3) / 3.0;
  const double predicted_rms = std::sqrt(2.0 * var_h + var_v);
  double sum_e2 = 0.0;
  const int seeds = 16;
  for (int seed = 1; seed <= seeds; ++seed) {
    const StrapdownResult r = strapdown(log.truth, simulate_imu(log.truth, spec, seed), true);
    sum_e2 += r.final_error.squaredNorm();
  }
  const double rms = std::sqrt(sum_e2 / seeds);
  EXPECT_GT(rms, 0.5 * predicted_rms);
  EXPECT_LT(rms, 2.0 * predicted_rms);
}

TEST(Imu, BiasesStartAtTheirSpreadAndWalk) {
  const ArcChainPath path = straight(2000.0);
  const DriveLog log = simulate_drive(path, TruckParams{}, spec_at(30.0, 1800.0));
  const ImuSpec spec;
  const auto imu = simulate_imu(log.truth, spec, 5);
  EXPECT_GT(imu.front().gyro_bias.norm(), 0.0);
  EXPECT_NE(imu.front().accel_bias, imu.back().accel_bias);
  EXPECT_LT(imu.front().gyro_bias.norm(), 6.0 * spec.gyro_bias_init);
}

TEST(Imu, ConstantSpeedOnFlatStraightReadsGravityOnZ) {
  const ArcChainPath path = straight(2000.0);
  DriveSpec drive = spec_at(25.0, 1500.0);
  drive.speed_wander_mps = 0.0;
  const DriveLog log = simulate_drive(path, TruckParams{}, drive);
  const auto imu = simulate_imu(log.truth, noise_free_imu(), 1);
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const ImuSample& m : imu) {
    EXPECT_NEAR(m.specific_force.z(), kG, 1e-3);
    mean += m.specific_force;
  }
  mean /= static_cast<double>(imu.size());
  EXPECT_NEAR(mean.z(), kG, 1e-4);
  EXPECT_NEAR(mean.x(), 0.0, 0.01);
  EXPECT_NEAR(mean.y(), 0.0, 0.01);

  // Uphill at constant speed, the accelerometer feels the slope: x = g sin(pitch).
  const ArcChainPath up = straight(2000.0, 0.05);
  const auto imu_up = simulate_imu(simulate_drive(up, TruckParams{}, drive).truth, noise_free_imu(), 1);
  double fx = 0;
  for (const ImuSample& m : imu_up) fx += m.specific_force.x();
  EXPECT_NEAR(fx / static_cast<double>(imu_up.size()), kG * std::sin(std::atan(0.05)), 0.01);
}

TEST(Gnss, LatLonRoundTripsToUtmWithinAMillimetre) {
  const ArcChainPath path = s_curve();
  const DriveLog log = simulate_drive(path, TruckParams{}, spec_at(30.0, 600.0));
  GnssSpec spec;
  spec.horizontal_noise_m = spec.vertical_noise_m = 0.0;
  spec.rate_hz = 5.0;
  const auto fixes = simulate_gnss(log.truth, spec, 1);
  ASSERT_GT(fixes.size(), 50u);
  for (const GnssSample& g : fixes) {
    ASSERT_TRUE(g.fix);
    int zone;
    bool north;
    double x, y;
    GeographicLib::UTMUPS::Forward(g.latitude, g.longitude, zone, north, x, y, 14);
    const TruthState s = interpolate(log.truth, g.t);
    EXPECT_EQ(zone, 14);
    EXPECT_TRUE(north);
    EXPECT_NEAR(x, s.position.x(), 1e-3);
    EXPECT_NEAR(y, s.position.y(), 1e-3);
    EXPECT_NEAR(g.altitude, s.position.z(), 1e-3);
  }
  // Texas, about 31 N 98 W.
  EXPECT_NEAR(fixes.front().latitude, 31.27, 0.1);
  EXPECT_NEAR(fixes.front().longitude, -97.74, 0.2);
}

TEST(Gnss, OutageWindowsHaveNoFix) {
  const ArcChainPath path = straight(2000.0);
  const DriveLog log = simulate_drive(path, TruckParams{}, spec_at(30.0, 1500.0));
  GnssSpec spec;
  spec.rate_hz = 10.0;
  spec.outages = {{5.0, 12.0}, {30.0, 31.0}};
  int in = 0, out = 0;
  for (const GnssSample& g : simulate_gnss(log.truth, spec, 2)) {
    const double t = static_cast<double>(g.t - log.truth.front().t) * 1e-9;
    const bool outage = (t >= 5.0 - 1e-6 && t <= 12.0 + 1e-6) || (t >= 30.0 - 1e-6 && t <= 31.0 + 1e-6);
    const bool edge = std::abs(t - 5.0) < 1e-3 || std::abs(t - 12.0) < 1e-3 || std::abs(t - 30.0) < 1e-3 ||
                      std::abs(t - 31.0) < 1e-3;
    if (edge) continue;
    EXPECT_EQ(g.fix, !outage) << "t = " << t;
    (outage ? in : out)++;
  }
  EXPECT_GT(in, 70);
  EXPECT_GT(out, 300);
}

TEST(Gnss, NoiseStdMatchesTheSpec) {
  const ArcChainPath path = straight(4000.0);
  const DriveLog log = simulate_drive(path, TruckParams{}, spec_at(30.0, 3900.0));
  GnssSpec spec;
  spec.rate_hz = 10.0;
  spec.horizontal_noise_m = 1.5;
  spec.vertical_noise_m = 3.0;
  double se = 0, sn = 0, su = 0;
  int n = 0;
  for (const GnssSample& g : simulate_gnss(log.truth, spec, 9)) {
    ASSERT_TRUE(g.fix);
    EXPECT_EQ(g.horizontal_sigma, 1.5);
    EXPECT_EQ(g.vertical_sigma, 3.0);
    const TruthState s = interpolate(log.truth, g.t);
    se += std::pow(g.easting - s.position.x(), 2);
    sn += std::pow(g.northing - s.position.y(), 2);
    su += std::pow(g.altitude - s.position.z(), 2);
    ++n;
  }
  ASSERT_GT(n, 1000);
  EXPECT_NEAR(std::sqrt(se / n), 1.5, 0.15);
  EXPECT_NEAR(std::sqrt(sn / n), 1.5, 0.15);
  EXPECT_NEAR(std::sqrt(su / n), 3.0, 0.3);
}

TEST(Truth, InterpolateIsLinearBetweenSamplesAndClampsAtTheEnds) {
  const ArcChainPath path = s_curve();
  const DriveLog log = simulate_drive(path, TruckParams{}, spec_at(30.0, 400.0));
  const TruthState& a = log.truth[10];
  const TruthState& b = log.truth[11];
  const TruthState m = interpolate(log.truth, (a.t + b.t) / 2);
  EXPECT_NEAR((m.position - 0.5 * (a.position + b.position)).norm(), 0.0, 1e-9);
  EXPECT_NEAR(m.orientation.angularDistance(a.orientation), 0.5 * a.orientation.angularDistance(b.orientation), 1e-9);
  EXPECT_EQ(interpolate(log.truth, a.t).position, a.position);
  EXPECT_EQ(interpolate(log.truth, log.truth.front().t - 1000).position, log.truth.front().position);
  EXPECT_EQ(interpolate(log.truth, log.truth.back().t + 1000).position, log.truth.back().position);
}

TEST(Truth, PoseLiesOnTheBankedGradedSurface) {
  const ArcChainPath path = s_curve();
  const DriveLog log = simulate_drive(path, TruckParams{}, spec_at(30.0, 1500.0));
  for (size_t i = 0; i < log.truth.size(); i += 50) {
    const TruthState& s = log.truth[i];
    const RoadCoord rc = path.project(s.position.x(), s.position.y());
    EXPECT_NEAR(s.position.z(), path.frame_at(rc.s, rc.d).position.z(), 1e-3);
    // Body z is close to the road normal: pitch from grade, roll from bank plus body roll.
    const Eigen::Vector3d up = s.orientation * Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d fwd = s.orientation * Eigen::Vector3d::UnitX();
    EXPECT_NEAR(std::asin(fwd.z()), std::atan(0.02), 0.005);
    EXPECT_NEAR(up.z(), std::cos(0.02) * std::cos(std::atan(0.02)), 1e-3);
  }
}

TEST(Truck, DriveOfOneKilometreRunsFast) {
  const ArcChainPath path = straight(1200.0);
  const auto t0 = std::chrono::steady_clock::now();
  const DriveLog log = simulate_drive(path, TruckParams{}, spec_at(30.0, 1000.0));
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  std::printf("simulate_drive, 1 km at 30 m/s: %.1f ms (%zu truth samples)\n", ms, log.truth.size());
  EXPECT_LT(ms, 2000.0);
}

}  // namespace
}  // namespace milepost::sim

namespace milepost::sim {
namespace {

TEST(ImuGrade, GradesOrderTheirNoiseAndRejectUnknownNames) {
  const ImuSpec nav = ImuSpec::grade("navigation"), tac = ImuSpec::grade("tactical"),
                car = ImuSpec::grade("automotive");
  EXPECT_LT(nav.gyro_noise, tac.gyro_noise);
  EXPECT_LT(tac.gyro_noise, car.gyro_noise);
  EXPECT_LT(nav.accel_bias_walk, tac.accel_bias_walk);
  EXPECT_LT(tac.accel_bias_walk, car.accel_bias_walk);
  EXPECT_DOUBLE_EQ(tac.gyro_noise, ImuSpec{}.gyro_noise);
  EXPECT_THROW(ImuSpec::grade("consumer-ish"), std::invalid_argument);
}

}  // namespace
}  // namespace milepost::sim
