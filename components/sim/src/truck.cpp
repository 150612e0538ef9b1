// The true truck and its driver.
//
// The truck is a planar dynamic bicycle model with linear tyres lying on the banked and graded
// road surface; gravity enters through the road plane's tilt. It is integrated (RK4, 1 kHz) twice
// over: in world coordinates (x, y, yaw), which are smooth whatever the road's curvature does and
// give the pose, and in road coordinates (s along the reference line, d to its left), which the
// driver steers by and which give the surface height, grade and bank under the truck. A gentle
// correction keeps (s, d) on the world position should the road's curvature and heading disagree.
// Every derivative that the ground truth and the IMU report (body velocity, angular velocity,
// kinematic acceleration) is a central difference of the 3D pose, so the IMU integrates back to
// the recorded trajectory.
#include <algorithm>
#include <cmath>
#include <deque>

#include "milepost/common/noise.hpp"
#include "milepost/common/track.hpp"
#include "milepost/sim/truck.hpp"

namespace milepost::sim {
namespace {

constexpr double kGravity = 9.80665;
constexpr double kAirDensity = 1.225;
constexpr double kStepS = 1e-3;              // integration step
constexpr int kTruthEvery = 10;              // 100 Hz
constexpr int kCommandEvery = 20;            // 50 Hz: the driver and the VCU run at this rate
// Central differences over one truth period either side: the IMU then sums a kink of the road
// surface (a bank ramp starting, a curvature step) into exactly the velocity change it causes.
constexpr int kDiffHalfSteps = kTruthEvery;
constexpr double kMaxSpeed = 120.0 / 3.6;
constexpr double kDynamicAboveMps = 2.0;     // fully dynamic bicycle model above this speed
constexpr double kKinematicBelowMps = 1.0;   // fully kinematic below this speed
constexpr double kEndMarginM = 20.0;
constexpr double kRoadCoordCorrection = 0.01;  // share of the mismatch removed per step (10 /s)

// Controller gains (the "driver"). Lateral: desired lateral acceleration toward the target
// offset, converted to a steering angle with the truck's understeer gradient.
constexpr double kLatP = 0.5, kLatD = 1.3, kLatI = 0.03, kLatIMax = 0.5;
// The feed-forward looks this far ahead: the actuator's dead time and lag plus the slow build-up
// of tyre slip on a heavy truck.
constexpr double kPreviewS = 0.6;
constexpr double kSpeedP = 0.4, kSpeedI = 0.05;
constexpr double kSteerJitterTau = 0.4, kSpeedWanderTau = 20.0;
constexpr double kAccelCommandNoise = 0.02;   // m/s^2, white per command
constexpr double kSpeedMeasNoise = 0.02;      // m/s
constexpr double kSteerMeasNoise = 2e-4;      // rad

double smoothstep5(double x) { return x * x * x * (10.0 + x * (-15.0 + 6.0 * x)); }
double smoothstep5_d(double x) { return 30.0 * x * x * (1.0 - x) * (1.0 - x); }
double smoothstep5_dd(double x) { return 60.0 * x * (1.0 - x) * (1.0 - 2.0 * x); }

// Integrated state: road coordinates (s, d), world pose (x, y from the start, yaw), body motion,
// steering and powertrain actuators, body roll, odometer.
enum Index { S, D, X, Y, PSI, VX, VY, R, DELTA, ACCEL, ROLL, ODO, kStateSize };
using State = Eigen::Matrix<double, kStateSize, 1>;

Eigen::Matrix3d rot_z(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix(); }
Eigen::Matrix3d rot_y(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitY()).toRotationMatrix(); }
Eigen::Matrix3d rot_x(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX()).toRotationMatrix(); }

// Road plane at a frame: x along the tangent (up the grade), y to the left on the banked surface.
Eigen::Matrix3d road_rotation(const RoadFrame& f) {
  return rot_z(f.heading) * rot_y(-std::atan(f.grade)) * rot_x(f.superelevation);
}

struct Inputs {
  double steering = 0.0;      // delayed steering command reaching the actuator
  double acceleration = 0.0;  // clamped acceleration command reaching the powertrain
};

struct Model {
  const LanePath& path;
  const TruckParams& p;

  double b() const { return p.wheelbase_m - p.cg_to_front_m; }
  double understeer_gradient() const {
    return p.mass_kg / p.wheelbase_m * (b() / p.cornering_front - p.cg_to_front_m / p.cornering_rear);
  }
  double resistance(double vx) const {
    const double drag = 0.5 * kAirDensity * p.drag_coefficient * p.frontal_area_m2 * vx * std::abs(vx);
    return drag / p.mass_kg + p.rolling_resistance * kGravity * std::tanh(vx / 0.1);
  }

  // Time derivative of the state; `lateral_accel` is the acceleration along body y in the road
  // plane (what the suspension feels, without gravity).
  State derivative(const State& x, const Inputs& u, double* lateral_accel = nullptr) const {
    const RoadFrame ref = path.frame_at(x[S], 0.0);
    const double a = p.cg_to_front_m, bb = b();
    const double vx = x[VX], vy = x[VY], r = x[R], delta = x[DELTA];

    // Gravity in the road plane (tangent, left), then turned by the heading error.
    const double pitch = std::atan(ref.grade);
    const double g_t = -kGravity * std::sin(pitch);
    const double g_l = -kGravity * std::sin(ref.superelevation) * std::cos(pitch);
    const double epsi = std::remainder(x[PSI] - ref.heading, 2.0 * M_PI);
    const double ce = std::cos(epsi), se = std::sin(epsi);
    const double gx = ce * g_t + se * g_l;
    const double gy = -se * g_t + ce * g_l;

    const double vxe = std::max(vx, 0.5);
    const double alpha_f = delta - (vy + a * r) / vxe;
    const double alpha_r = -(vy - bb * r) / vxe;
    const double fyf = p.cornering_front * alpha_f;
    const double fyr = p.cornering_rear * alpha_r;

    double vy_dot = (fyf * std::cos(delta) + fyr) / p.mass_kg + gy - vx * r;
    double r_dot = (a * fyf * std::cos(delta) - bb * fyr) / p.yaw_inertia;
    // The dynamic model is singular as v -> 0: blend to the kinematic one at low speed.
    const double w = std::clamp((vx - kKinematicBelowMps) / (kDynamicAboveMps - kKinematicBelowMps), 0.0, 1.0);
    if (w < 1.0) {
      constexpr double kRelax = 0.05;
      const double r_kin = vx * std::tan(delta) / p.wheelbase_m;
      const double vy_kin = bb * r_kin;
      const double ws = w * w * (3.0 - 2.0 * w);
      vy_dot = ws * vy_dot + (1.0 - ws) * (vy_kin - vy) / kRelax;
      r_dot = ws * r_dot + (1.0 - ws) * (r_kin - r) / kRelax;
    }

    State dx;
    const double s_dot = (vx * ce - vy * se) / (1.0 - ref.curvature * x[D]);
    dx[S] = s_dot;
    dx[D] = vx * se + vy * ce;
    // World velocity: the body velocity on the tilted road plane, seen from above.
    const Eigen::Vector3d v_world = road_rotation(ref) * (Eigen::Vector3d() << vx * ce - vy * se, vx * se + vy * ce, 0.0).finished();
    dx[X] = v_world.x();
    dx[Y] = v_world.y();
    dx[PSI] = r;
    dx[VX] = x[ACCEL] - resistance(vx) + gx + vy * r - fyf * std::sin(delta) / p.mass_kg;
    dx[VY] = vy_dot;
    dx[R] = r_dot;
    dx[DELTA] = (u.steering - delta) / std::max(p.steering_lag_s, kStepS);
    dx[ACCEL] = (u.acceleration - x[ACCEL]) / std::max(p.powertrain_lag_s, kStepS);
    const double ay = vy_dot + vx * r;
    // Body rolls outward: a left turn (ay > 0) lifts the left side, positive roll in FLU.
    dx[ROLL] = (p.roll_gradient * ay - x[ROLL]) / std::max(p.roll_lag_s, kStepS);
    dx[ODO] = std::hypot(vx, vy);
    if (lateral_accel) *lateral_accel = ay;
    return dx;
  }

  State rk4(const State& x, const Inputs& u, double h) const {
    const State k1 = derivative(x, u);
    const State k2 = derivative(x + 0.5 * h * k1, u);
    const State k3 = derivative(x + 0.5 * h * k2, u);
    const State k4 = derivative(x + h * k3, u);
    State next = x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    next[DELTA] = std::clamp(next[DELTA], -p.max_steering_rad, p.max_steering_rad);
    next[VX] = std::max(next[VX], 0.0);
    return next;
  }
};

// The lane the driver aims for, as a smooth lateral offset d_target(s) with its derivatives.
class LanePlan {
 public:
  LanePlan(const LanePath& path, const DriveSpec& spec, double speed) {
    double d = path.lane_center(std::clamp(spec.start_lane, 0, std::max(path.lane_count() - 1, 0)));
    start_d_ = d;
    auto changes = spec.lane_changes;
    std::stable_sort(changes.begin(), changes.end(),
                     [](const auto& x, const auto& y) { return x.first < y.first; });
    const double length = std::max(speed * spec.lane_change_duration_s, 1.0);
    for (const auto& [s, lane] : changes) {
      const double to = path.lane_center(std::clamp(lane, 0, std::max(path.lane_count() - 1, 0)));
      segments_.push_back({s, length, d, to});
      d = to;
    }
  }

  // Offset, d/ds and d^2/ds^2 of the target at s.
  void at(double s, double& d, double& d1, double& d2) const {
    d = start_d_;
    d1 = d2 = 0.0;
    for (const Segment& g : segments_) {
      if (s <= g.s0) break;
      const double x = (s - g.s0) / g.length;
      if (x >= 1.0) {
        d = g.to;
        continue;
      }
      const double delta = g.to - g.from;
      d = g.from + delta * smoothstep5(x);
      d1 = delta * smoothstep5_d(x) / g.length;
      d2 = delta * smoothstep5_dd(x) / (g.length * g.length);
      break;
    }
  }

 private:
  struct Segment {
    double s0, length, from, to;
  };
  double start_d_ = 0.0;
  std::vector<Segment> segments_;
};

// One 3D pose on the road surface, kept for the central differences.
struct SurfacePose {
  Eigen::Vector3d position;
  Eigen::Matrix3d rotation;
  State state;
  Eigen::Vector2d mismatch;  // world position minus where (s, d) puts it, horizontal
  RoadFrame frame;
};

SurfacePose surface_pose(const LanePath& path, const State& x, const Eigen::Vector3d& origin) {
  const RoadFrame f = path.frame_at(x[S], x[D]);
  SurfacePose pose;
  // Positions relative to the first pose, so the second differences keep their precision at
  // UTM magnitudes. The height is the road surface's under the truck.
  pose.position = Eigen::Vector3d(x[X], x[Y], f.position.z() - origin.z());
  pose.rotation = road_rotation(f) * rot_z(x[PSI] - f.heading) * rot_x(x[ROLL]);
  pose.state = x;
  pose.mismatch = pose.position.head<2>() - (f.position - origin).head<2>();
  pose.frame = f;
  return pose;
}

Eigen::Vector3d log_so3(const Eigen::Matrix3d& r) {
  const Eigen::AngleAxisd aa(r);
  return aa.angle() * aa.axis();
}

TruthState truth_from(const SurfacePose& before, const SurfacePose& at, const SurfacePose& after, double h,
                      const Eigen::Vector3d& origin, TimeNs t) {
  TruthState ts;
  ts.t = t;
  ts.position = at.position + origin;
  Eigen::Quaterniond q(at.rotation);
  q.normalize();
  ts.orientation = q;
  const Eigen::Vector3d v_world = (after.position - before.position) / (2.0 * h);
  const Eigen::Vector3d a_world = (after.position - 2.0 * at.position + before.position) / (h * h);
  ts.velocity_body = at.rotation.transpose() * v_world;
  ts.acceleration_body = at.rotation.transpose() * a_world;
  // Body rate at the middle sample: the rotation from before to after, in the body frame.
  const Eigen::Vector3d w = log_so3(before.rotation.transpose() * after.rotation) / (2.0 * h);
  ts.angular_velocity_body = w;
  ts.steering_angle = at.state[DELTA];
  ts.odometer = at.state[ODO];
  ts.s = at.state[S];
  return ts;
}

}  // namespace

DriveLog simulate_drive(const LanePath& path, const TruckParams& truck, const DriveSpec& spec) {
  DriveLog log;
  const Model model{path, truck};
  const double target_speed = std::clamp(spec.speed_mps, 0.0, kMaxSpeed);
  const double end_s = spec.end_s > 0.0 ? std::min(spec.end_s, path.length())
                                        : std::max(path.length() - kEndMarginM, spec.start_s);
  const LanePlan plan(path, spec, std::max(target_speed, 1.0));
  GaussianNoise noise(spec.seed);
  GaussMarkov steer_jitter(spec.steering_jitter_rad, kSteerJitterTau, kCommandEvery * kStepS);
  GaussMarkov speed_wander(spec.speed_wander_mps, kSpeedWanderTau, kCommandEvery * kStepS);
  const double k_us = model.understeer_gradient();
  const double wheelbase = truck.wheelbase_m;

  // Start in steady state on the lane at the target speed: yaw rate of the path, the steering
  // and tyre slip that hold it, the powertrain balancing the resistances.
  State x = State::Zero();
  double d0, d0_1, d0_2;
  plan.at(spec.start_s, d0, d0_1, d0_2);
  x[S] = spec.start_s;
  x[D] = d0;
  x[VX] = target_speed;
  const RoadFrame f0 = path.frame_at(spec.start_s, 0.0);
  x[PSI] = f0.heading;
  const double kappa0 = f0.curvature / (1.0 - f0.curvature * d0);
  const double ay0 = target_speed * target_speed * kappa0;
  const double a_tire0 = ay0 + kGravity * std::sin(f0.superelevation);
  x[R] = target_speed * kappa0;
  x[DELTA] = std::clamp(wheelbase * kappa0 + k_us * a_tire0, -truck.max_steering_rad, truck.max_steering_rad);
  const double fyr0 = truck.mass_kg * a_tire0 * truck.cg_to_front_m / wheelbase;
  x[VY] = model.b() * x[R] - target_speed * fyr0 / truck.cornering_rear;
  x[ACCEL] = model.resistance(target_speed) + kGravity * std::sin(std::atan(f0.grade));
  x[ROLL] = truck.roll_gradient * ay0;

  const int delay_steps = std::max(0, static_cast<int>(std::lround(truck.steering_delay_s / kStepS)));
  std::deque<double> steering_line(static_cast<size_t>(delay_steps), x[DELTA]);
  double steering_command = x[DELTA];
  double accel_command = x[ACCEL];
  double speed_integral = kSpeedI > 0 ? x[ACCEL] / kSpeedI : 0.0;
  double lateral_integral = 0.0;

  const double distance = std::max(end_s - spec.start_s, 0.0);
  const long max_steps = static_cast<long>((2.0 * distance / std::max(target_speed, 1.0) + 60.0) / kStepS);
  const Eigen::Vector3d origin = path.frame_at(spec.start_s, d0).position;

  // The simulation starts kDiffHalfSteps before the first truth sample, so that sample already
  // has its central differences.
  std::deque<SurfacePose> poses;
  const double h = kDiffHalfSteps * kStepS;
  for (long n = -kDiffHalfSteps; n <= max_steps; ++n) {
    poses.push_back(surface_pose(path, x, origin));
    {
      // Keep the road coordinates on the world position (a no-op for a self-consistent road).
      const RoadFrame& f = poses.back().frame;
      const Eigen::Vector2d& m = poses.back().mismatch;
      const Eigen::Vector2d t(std::cos(f.heading), std::sin(f.heading));
      const Eigen::Vector2d nrm(-t.y(), t.x());
      x[S] += kRoadCoordCorrection * t.dot(m) / std::cos(std::atan(f.grade));
      x[D] += kRoadCoordCorrection * nrm.dot(m) / std::max(std::cos(f.superelevation), 0.5);
    }
    if (static_cast<int>(poses.size()) > 2 * kDiffHalfSteps + 1) poses.pop_front();
    const long m = n - kDiffHalfSteps;  // the step whose truth is now complete
    if (m >= 0 && m % kTruthEvery == 0 && static_cast<int>(poses.size()) == 2 * kDiffHalfSteps + 1) {
      const TimeNs t = spec.start_time + static_cast<TimeNs>(m) * 1000000LL;
      log.truth.push_back(truth_from(poses.front(), poses[kDiffHalfSteps], poses.back(), h, origin, t));
      if (log.truth.back().s >= end_s) break;
    }

    if (n >= 0 && n % kCommandEvery == 0) {
      const double dt = kCommandEvery * kStepS;
      // The driver: lateral acceleration toward the target offset (PID on the offset error,
      // feed-forward of the path and lane-change curvature), turned into a road-wheel angle with
      // the understeer gradient and the bank the tyres must hold against.
      const RoadFrame ref = path.frame_at(x[S], 0.0);
      double dt_s, dt_1, dt_2, dp_s, dp_1, dp_2;
      plan.at(x[S], dt_s, dt_1, dt_2);
      const double s_preview = x[S] + kPreviewS * x[VX];
      plan.at(s_preview, dp_s, dp_1, dp_2);
      const RoadFrame ahead = path.frame_at(std::min(s_preview, path.length()), 0.0);
      const double epsi = std::remainder(x[PSI] - ref.heading, 2.0 * M_PI);
      const double ce = std::cos(epsi), se = std::sin(epsi);
      const double s_dot = (x[VX] * ce - x[VY] * se) / (1.0 - ref.curvature * x[D]);
      const double d_dot = x[VX] * se + x[VY] * ce;
      const double e = x[D] - dt_s;
      const double e_dot = d_dot - dt_1 * s_dot;
      lateral_integral = std::clamp(lateral_integral + e * dt, -kLatIMax / kLatI, kLatIMax / kLatI);
      const double kappa_lane = ahead.curvature / (1.0 - ahead.curvature * dp_s);
      const double d_ddot_des = dp_2 * s_dot * s_dot - kLatP * e - kLatD * e_dot - kLatI * lateral_integral;
      const double ay_des = x[VX] * x[VX] * kappa_lane + d_ddot_des;
      const double vc = std::max(x[VX], 3.0);
      steering_command = wheelbase / (vc * vc) * ay_des + k_us * (ay_des + kGravity * std::sin(ahead.superelevation)) +
                         steer_jitter.step(noise);
      steering_command = std::clamp(steering_command, -truck.max_steering_rad, truck.max_steering_rad);

      // Speed: PI to the (slowly wandering) target, with anti-windup at the actuator limits.
      const double v_target = std::clamp(target_speed + speed_wander.step(noise), 0.0, kMaxSpeed);
      const double ev = v_target - x[VX];
      const double unclamped = kSpeedP * ev + kSpeedI * (speed_integral + ev * dt);
      if (unclamped < truck.max_accel && unclamped > truck.max_decel) speed_integral += ev * dt;
      accel_command = std::clamp(kSpeedP * ev + kSpeedI * speed_integral + noise.normal(kAccelCommandNoise),
                                 truck.max_decel, truck.max_accel);

      CommandSample c;
      c.t = spec.start_time + static_cast<TimeNs>(n) * 1000000LL;
      c.steering_command = steering_command;
      c.acceleration_command = accel_command;
      c.measured_speed = std::hypot(x[VX], x[VY]) + noise.normal(kSpeedMeasNoise);
      c.measured_steering_angle = x[DELTA] + noise.normal(kSteerMeasNoise);
      log.commands.push_back(c);
    }

    // Steering dead time: the actuator sees the command of delay_steps ago.
    Inputs u;
    u.acceleration = accel_command;
    if (delay_steps > 0) {
      u.steering = steering_line.front();
      steering_line.pop_front();
      steering_line.push_back(steering_command);
    } else {
      u.steering = steering_command;
    }
    x = model.rk4(x, u, kStepS);
  }
  // The driver runs a few steps past the last truth sample; the VCU record ends with the truth.
  while (!log.truth.empty() && !log.commands.empty() && log.commands.back().t > log.truth.back().t) {
    log.commands.pop_back();
  }
  return log;
}

TruthState interpolate(const std::vector<TruthState>& log, TimeNs t) {
  if (log.empty()) return TruthState{};
  if (t <= log.front().t) return log.front();
  if (t >= log.back().t) return log.back();
  const track::Span span = track::locate(log, t);
  if (span.exact()) return log[span.upper];
  const TruthState& a = log[span.lower];
  const TruthState& b = log[span.upper];
  const double w = span.fraction;
  TruthState out;
  out.t = t;
  out.position = track::lerp(a.position, b.position, w);
  out.orientation = a.orientation.slerp(w, b.orientation);  // not normalized again: the clips' bytes depend on it
  out.velocity_body = track::lerp(a.velocity_body, b.velocity_body, w);
  out.angular_velocity_body = track::lerp(a.angular_velocity_body, b.angular_velocity_body, w);
  out.acceleration_body = track::lerp(a.acceleration_body, b.acceleration_body, w);
  out.steering_angle = track::lerp(a.steering_angle, b.steering_angle, w);
  out.odometer = track::lerp(a.odometer, b.odometer, w);
  out.s = track::lerp(a.s, b.s, w);
  return out;
}

}  // namespace milepost::sim
