#pragma once
// Short simulated drives for the ESKF tests: the simulator's truck on a road of arcs and
// straights (no world, no LiDAR), its IMU, and LiDAR poses synthesized from the truth with known
// noise, delivered late as the localizer would deliver them.
#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include <milepost/msg/types.hpp>

#include "milepost/common/time.hpp"
#include "milepost/eskf/eskf.hpp"
#include "milepost/eskf/messages.hpp"
#include "milepost/sim/sensors.hpp"
#include "milepost/sim/truck.hpp"

namespace milepost::eskf::testing {

// Arcs and straights with a constant grade; s is the arc length along the surface.
class ArcRoad : public sim::LanePath {
 public:
  struct Piece {
    double length, curvature;
  };
  ArcRoad(std::vector<Piece> pieces, double grade, Eigen::Vector3d origin, double heading)
      : pieces_(std::move(pieces)), grade_(grade) {
    Start st{0.0, origin, heading};
    for (const Piece& p : pieces_) {
      starts_.push_back(st);
      const sim::RoadFrame f = along(starts_.size() - 1, p.length);
      st = Start{st.s + p.length, f.position, f.heading};
      length_ = st.s;
    }
  }
  double length() const override { return length_; }
  int lane_count() const override { return 3; }
  double lane_center(int lane) const override { return (lane + 0.5) * 3.66; }
  sim::RoadFrame frame_at(double s, double lateral) const override {
    s = std::clamp(s, 0.0, length_);
    size_t i = 0;
    while (i + 1 < starts_.size() && s >= starts_[i + 1].s) ++i;
    sim::RoadFrame f = along(i, s - starts_[i].s);
    f.position += lateral * Eigen::Vector3d(-std::sin(f.heading), std::cos(f.heading), 0.0);
    return f;
  }
  sim::RoadCoord project(double x, double y) const override {
    const Eigen::Vector2d q(x, y);
    double best_s = 0.0, best = 1e300;
    for (double s = 0.0; s <= length_; s += 2.0) {
      const double d = (frame_at(s, 0.0).position.head<2>() - q).squaredNorm();
      if (d < best) best = d, best_s = s;
    }
    double s = best_s;
    for (int it = 0; it < 20; ++it) {
      const sim::RoadFrame f = frame_at(s, 0.0);
      const Eigen::Vector2d t(std::cos(f.heading), std::sin(f.heading));
      const double step = t.dot(q - f.position.head<2>()) * std::sqrt(1.0 + grade_ * grade_);
      s += step;
      if (std::abs(step) < 1e-9) break;
    }
    const sim::RoadFrame f = frame_at(s, 0.0);
    return {s, Eigen::Vector2d(-std::sin(f.heading), std::cos(f.heading)).dot(q - f.position.head<2>())};
  }

 private:
  struct Start {
    double s;
    Eigen::Vector3d position;
    double heading;
  };
  sim::RoadFrame along(size_t i, double u) const {
    const Start& st = starts_[i];
    const double k = pieces_[i].curvature, c = 1.0 / std::sqrt(1.0 + grade_ * grade_);
    sim::RoadFrame f;
    f.heading = st.heading + k * u;
    if (std::abs(k) < 1e-12) {
      f.position = st.position + u * Eigen::Vector3d(c * std::cos(st.heading), c * std::sin(st.heading), c * grade_);
    } else {
      f.position = st.position + Eigen::Vector3d(c * (std::sin(f.heading) - std::sin(st.heading)) / k,
                                                 c * (std::cos(st.heading) - std::cos(f.heading)) / k, c * grade_ * u);
    }
    f.curvature = k;
    f.grade = grade_;
    return f;
  }
  std::vector<Piece> pieces_;
  std::vector<Start> starts_;
  double length_ = 0.0;
  double grade_;
};

// Zone 14N, as the simulator's worlds.
inline const Eigen::Vector3d kOrigin(620000.0, 3460000.0, 150.0);

inline ArcRoad winding_road() {
  return ArcRoad({{100.0, 0.0}, {500.0, 1.0 / 600.0}, {500.0, -1.0 / 600.0}, {1500.0, 0.0}}, 0.02, kOrigin, 0.4);
}

// `seconds` of driving at `speed` m/s.
inline sim::DriveLog drive(double seconds, double speed = 25.0, uint64_t seed = 1) {
  static const ArcRoad road = winding_road();
  sim::DriveSpec spec;
  spec.speed_mps = speed;
  spec.end_s = std::min(road.length() - 50.0, 20.0 + speed * seconds);
  spec.seed = seed;
  return sim::simulate_drive(road, sim::TruckParams{}, spec);
}

inline sim::ImuSpec noise_free_imu() {
  sim::ImuSpec s;
  s.gyro_noise = s.accel_noise = s.gyro_bias_walk = s.accel_bias_walk = s.gyro_bias_init = s.accel_bias_init = 0.0;
  return s;
}

// The filter's configuration for an IMU of this grade (densities from per-sample sigmas).
inline EskfConfig config_for(const sim::ImuSpec& s) {
  EskfConfig c;
  const double dt = 1.0 / s.rate_hz;
  c.imu.gyro_noise_density = std::max(1e-7, s.gyro_noise * std::sqrt(dt));
  c.imu.accel_noise_density = std::max(1e-6, s.accel_noise * std::sqrt(dt));
  c.imu.gyro_bias_walk = s.gyro_bias_walk;
  c.imu.accel_bias_walk = s.accel_bias_walk;
  c.imu.gyro_bias_init_std = std::max(1e-6, s.gyro_bias_init);
  c.imu.accel_bias_init_std = std::max(1e-5, s.accel_bias_init);
  // The test's poses have white errors of exactly the covariance they report, unlike the
  // localizer's, which persist from scan to scan: taken as they are.
  c.lidar.covariance_scale = 1.0;
  c.lidar.covariance_scale_lateral = 1.0;
  c.lidar.covariance_scale_yaw = 1.0;
  return c;
}

// A state in UTM heading `yaw` at 20 m/s along it: where the single-update tests start a filter.
inline NominalState moving_state(double yaw) {
  NominalState x;
  x.p = Eigen::Vector3d(620000.0, 3460000.0, 150.0);
  x.R = so3::exp(Eigen::Vector3d(0.0, 0.0, yaw));
  x.v = x.R * Eigen::Vector3d(20.0, 0.0, 0.0);
  return x;
}

inline NominalState truth_state(const sim::TruthState& s) {
  NominalState x;
  x.p = s.position;
  x.R = s.orientation.toRotationMatrix();
  x.v = x.R * s.velocity_body;
  return x;
}

// Starts the filter at the truth of the first IMU sample with a small initial covariance.
inline void start_at_truth(Eskf& f, const sim::DriveLog& log, const sim::ImuSample& first) {
  ErrorCovariance P = ErrorCovariance::Zero();
  const double sp = 0.05, sv = 0.05, sa = 0.1 * M_PI / 180.0;
  P.block<3, 3>(kP, kP) = Eigen::Matrix3d::Identity() * sp * sp;
  P.block<3, 3>(kV, kV) = Eigen::Matrix3d::Identity() * sv * sv;
  P.block<3, 3>(kTheta, kTheta) = Eigen::Matrix3d::Identity() * sa * sa;
  P.block<3, 3>(kBg, kBg) = Eigen::Matrix3d::Identity() * std::pow(f.config().imu.gyro_bias_init_std, 2);
  P.block<3, 3>(kBa, kBa) = Eigen::Matrix3d::Identity() * std::pow(f.config().imu.accel_bias_init_std, 2);
  f.start(first.t, truth_state(sim::interpolate(log.truth, first.t)), P, first.angular_velocity, first.specific_force);
}

struct PoseNoise {
  double xy_std = 0.05, z_std = 0.03;
  double roll_pitch_std = 0.05 * M_PI / 180.0, yaw_std = 0.1 * M_PI / 180.0;
  // An along-road error that persists from scan to scan, as the localizer's does: a first-order
  // Gauss-Markov process with this standard deviation and time constant (0: none).
  double along_persistent_std = 0.0, along_persistent_time_s = 2.0;
};

// A LiDAR pose at `t` from the truth: position noise in the body frame and attitude noise on the
// right, with the matching covariance (right perturbation, the IDL's convention). `along` is the
// persistent along-road error of this scan (its variance is in the reported covariance).
inline msg::LidarPose lidar_pose(const sim::DriveLog& log, TimeNs t, const PoseNoise& n, std::mt19937_64& rng,
                                 uint64_t seq, double along = 0.0) {
  std::normal_distribution<double> g(0.0, 1.0);
  const sim::TruthState s = sim::interpolate(log.truth, t);
  const Eigen::Matrix3d R = s.orientation.toRotationMatrix();
  const Eigen::Vector3d np(n.xy_std * g(rng) + along, n.xy_std * g(rng), n.z_std * g(rng));
  const Eigen::Vector3d na(n.roll_pitch_std * g(rng), n.roll_pitch_std * g(rng), n.yaw_std * g(rng));
  const Eigen::Vector3d p = s.position + R * np;
  const Eigen::Quaterniond q(R * so3::exp(na));
  msg::LidarPose m;
  m.header().stamp(to_msg_time(t));
  m.header().seq(seq);
  m.header().frame_id("utm");
  m.pose().position().x(p.x());
  m.pose().position().y(p.y());
  m.pose().position().z(p.z());
  m.pose().orientation().x(q.x());
  m.pose().orientation().y(q.y());
  m.pose().orientation().z(q.z());
  m.pose().orientation().w(q.w());
  const double var[6] = {n.xy_std * n.xy_std + n.along_persistent_std * n.along_persistent_std, n.xy_std * n.xy_std, n.z_std * n.z_std,
                         n.roll_pitch_std * n.roll_pitch_std, n.roll_pitch_std * n.roll_pitch_std, n.yaw_std * n.yaw_std};
  for (int i = 0; i < 6; ++i) m.covariance()[static_cast<size_t>(i * 7)] = var[i];
  m.status(msg::STATUS_OK);
  return m;
}

// The IMU message as the sensors publish it (sim::to_message, without the clip library).
inline msg::Imu imu_message(const sim::ImuSample& s, uint64_t seq) {
  msg::Imu m;
  m.header().stamp(to_msg_time(s.t));
  m.header().seq(seq);
  m.header().frame_id("base_link");
  m.orientation().w(1.0);
  m.orientation_covariance()[0] = -1.0;
  m.angular_velocity().x(s.angular_velocity.x());
  m.angular_velocity().y(s.angular_velocity.y());
  m.angular_velocity().z(s.angular_velocity.z());
  m.linear_acceleration().x(s.specific_force.x());
  m.linear_acceleration().y(s.specific_force.y());
  m.linear_acceleration().z(s.specific_force.z());
  return m;
}

// What reaches the filter, in arrival order.
struct Event {
  TimeNs arrival = 0;
  int order = 0;  // tie-break: IMU (0) before a pose (1) or a speed (2) arriving at the same time
  bool is_imu = true;
  msg::Imu imu;
  msg::LidarPose pose;
  bool is_speed = false;  // a measured speed: `speed` m/s at `stamp`
  TimeNs stamp = 0;
  double speed = 0.0;
};

struct Stream {
  std::vector<Event> events;
  std::vector<sim::ImuSample> imu;
};

// IMU at its stamps; 10 Hz poses (stamps offset from the IMU grid by `phase`) arriving after a
// delay uniform in [min_delay, max_delay]. `pose_until` (seconds from the start) ends the poses.
inline Stream make_stream(const sim::DriveLog& log, const sim::ImuSpec& spec, uint64_t seed, double min_delay,
                          double max_delay, double pose_until = 1e9, const PoseNoise& noise = {},
                          TimeNs phase = 3'000'000) {
  Stream s;
  s.imu = sim::simulate_imu(log.truth, spec, seed);
  uint64_t seq = 0;
  for (const sim::ImuSample& m : s.imu) {
    Event e;
    e.arrival = m.t;
    e.imu = imu_message(m, seq++);
    s.events.push_back(std::move(e));
  }
  std::mt19937_64 rng(seed * 7919 + 17);
  std::uniform_real_distribution<double> delay(min_delay, max_delay);
  const TimeNs t0 = s.imu.front().t, t1 = s.imu.back().t;
  seq = 0;
  std::normal_distribution<double> unit(0.0, 1.0);
  const double rho = std::exp(-0.1 / noise.along_persistent_time_s);
  double along = 0.0;
  for (TimeNs t = t0 + 100'000'000 + phase; t < t1 && to_seconds(t - t0) < pose_until; t += 100'000'000) {
    if (noise.along_persistent_std > 0.0) {
      along = seq == 0 ? noise.along_persistent_std * unit(rng)
                       : rho * along + std::sqrt(1.0 - rho * rho) * noise.along_persistent_std * unit(rng);
    }
    Event e;
    e.is_imu = false;
    e.order = 1;
    e.pose = lidar_pose(log, t, noise, rng, seq++, along);
    e.arrival = t + from_seconds(delay(rng));
    s.events.push_back(std::move(e));
  }
  std::stable_sort(s.events.begin(), s.events.end(), [](const Event& a, const Event& b) {
    return a.arrival != b.arrival ? a.arrival < b.arrival : a.order < b.order;
  });
  return s;
}

// The drive's measured speeds (50 Hz) times `scale`, arriving `delay_s` after their stamps.
inline void add_speeds(Stream& s, const sim::DriveLog& log, double scale = 1.0, double delay_s = 0.0) {
  for (const sim::CommandSample& c : log.commands) {
    Event e;
    e.is_imu = false;
    e.is_speed = true;
    e.order = 2;
    e.stamp = c.t;
    e.speed = scale * c.measured_speed;
    e.arrival = c.t + from_seconds(delay_s);
    s.events.push_back(e);
  }
  std::stable_sort(s.events.begin(), s.events.end(), [](const Event& a, const Event& b) {
    return a.arrival != b.arrival ? a.arrival < b.arrival : a.order < b.order;
  });
}

inline void feed(Eskf& f, const Event& e) {
  if (e.is_imu) {
    on_message(f, e.imu);
  } else if (e.is_speed) {
    f.on_speed(e.stamp, e.speed);
  } else {
    on_message(f, e.pose);
  }
}

// Errors of a state against the truth: position (world), velocity (world), attitude (right).
inline Eigen::Matrix<double, 9, 1> error9(const NominalState& x, const sim::TruthState& truth) {
  const NominalState t = truth_state(truth);
  Eigen::Matrix<double, 9, 1> e;
  e.segment<3>(0) = t.p - x.p;
  e.segment<3>(3) = t.v - x.v;
  e.segment<3>(6) = so3::log(x.R.transpose() * t.R);
  return e;
}

inline double yaw_error_deg(const NominalState& x, const sim::TruthState& truth) {
  return so3::wrap_angle(so3::yaw_of(x.R) - so3::yaw_of(truth.orientation.toRotationMatrix())) * 180.0 / M_PI;
}

struct RunErrors {
  std::vector<double> nees;          // 9-dof, at every IMU output after warm-up
  double max_horizontal = 0.0;       // m
  double max_yaw_deg = 0.0;
  double final_yaw_deg = 0.0;
  double final_horizontal = 0.0;
};

// Feeds the stream and measures every output against the truth after `warmup_s`.
inline RunErrors run(Eskf& f, const sim::DriveLog& log, const Stream& s, double warmup_s = 5.0) {
  RunErrors r;
  start_at_truth(f, log, s.imu.front());
  const TimeNs t0 = s.imu.front().t;
  for (const Event& e : s.events) {
    if (e.is_imu && from_msg_time(e.imu.header().stamp()) == t0) continue;  // the start
    feed(f, e);
    if (!e.is_imu || !f.started() || to_seconds(f.time() - t0) < warmup_s) continue;
    const sim::TruthState truth = sim::interpolate(log.truth, f.time());
    const Eigen::Matrix<double, 9, 1> err = error9(f.state(), truth);
    const Eigen::Matrix<double, 9, 9> P = f.covariance().topLeftCorner<9, 9>();
    r.nees.push_back(err.dot(P.ldlt().solve(err)));
    r.final_horizontal = err.head<2>().norm();
    r.final_yaw_deg = std::abs(yaw_error_deg(f.state(), truth));
    r.max_horizontal = std::max(r.max_horizontal, r.final_horizontal);
    r.max_yaw_deg = std::max(r.max_yaw_deg, r.final_yaw_deg);
  }
  return r;
}

inline double mean(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x;
  return v.empty() ? 0.0 : s / static_cast<double>(v.size());
}

}  // namespace milepost::eskf::testing
