#pragma once
// The Control EKF (DESIGN.md section 4): a small EKF over the truck model that takes the steering
// and acceleration commands as inputs and the ESKF's position, speed and heading as its
// measurement, so downstream control gets a smooth estimate that does not lag the truck: the
// commands say what the truck is about to do before the sensors see it.
//
// State (x, y, v, psi, r, a): world position (UTM ENU, m), speed (m/s), heading (rad,
// counter-clockwise from east), yaw rate (rad/s), longitudinal acceleration (m/s^2).
// Discrete model, Euler steps of at most max_step_s:
//   x += v cos(psi) dt, y += v sin(psi) dt, v += a dt, psi += r dt,
//   r += r_dot(v, r, a, steer, a_cmd) dt,  a += a_dot(...) dt      (TruckModel)
// Process noise enters through the inputs (white noise on the steering and acceleration
// commands, mapped by the model's input Jacobian), plus a small noise on every state.
//
// Pure: no DDS, no threads, no wall clock. The node and the offline runner feed it messages in
// stamp order: on_command() for /vehicle/command, on_eskf() for /localization/eskf (predict to
// its stamp, then update), output() for /localization/output.
#include "milepost/common/angles.hpp"
#include <Eigen/Core>
#include <cstdint>
#include <deque>

#include <milepost/msg/types.hpp>

#include "milepost/common/config.hpp"
#include "milepost/control_ekf/truck_model.hpp"

namespace milepost::control_ekf {

using TimeNs = int64_t;
using State = Eigen::Matrix<double, 6, 1>;
using Covariance = Eigen::Matrix<double, 6, 6>;
enum StateIndex { kX = 0, kY, kV, kPsi, kR, kA };

struct ControlEkfConfig {
  // Measurement noise (std dev) of the ESKF's output as the Control EKF sees it.
  double position_sigma_m = 0.05;
  double speed_sigma_mps = 0.05;
  double heading_sigma_rad = 0.002;
  // Input noise densities: the model's error, as if the commands were off by white noise.
  double steering_noise = 0.0015;     // rad / sqrt(s)
  double acceleration_noise = 0.3;    // m/s^2 / sqrt(s)
  // Small direct state noise densities (per sqrt(s)).
  double position_noise = 0.02;       // m
  double speed_noise = 0.02;          // m/s
  double heading_noise = 2e-4;        // rad
  double yaw_rate_noise = 2e-3;       // rad/s
  double acceleration_state_noise = 0.05;  // m/s^2
  // Initial std devs of the states the first measurement does not give.
  double initial_yaw_rate_sigma = 0.05;
  double initial_acceleration_sigma = 1.0;
  // What the model's psi is measured by: "yaw", the ESKF's body yaw (the heading control wants),
  // or "course", the direction of the ESKF's velocity (falling back to the yaw below
  // course_min_speed_mps), which is what the model's x += v cos(psi) dt moves along. They differ by
  // the sideslip, about 0.5 deg for a loaded truck in a highway curve. On the simulated 120 km/h
  // drive "yaw" gives the better yaw rate (see the README's yaw-rate experiment).
  std::string heading_measurement = "yaw";
  double course_min_speed_mps = 3.0;
  double max_step_s = 0.01;
  // No command for this long: inputs are held, status DEGRADED (REASON_MEASUREMENT_TIMEOUT).
  double command_timeout_s = 0.5;
  // A position innovation larger than this re-initializes the filter (the ESKF jumped).
  double reset_distance_m = 5.0;
  static void describe(config::Schema<ControlEkfConfig>& s);
};

struct ControlEkfCounters {
  uint64_t commands = 0;
  uint64_t commands_rejected = 0;  // out of order, duplicate stamp or not finite
  uint64_t measurements = 0;
  uint64_t measurements_rejected = 0;
  uint64_t resets = 0;
};

// The measurement z = (x, y, v, psi).
struct Measurement {
  TimeNs stamp = 0;
  double x = 0, y = 0, speed = 0, heading = 0;
};

struct Inputs {
  double steer = 0.0;
  double a_cmd = 0.0;
};

class ControlEkf {
 public:
  ControlEkf(TruckModel model, ControlEkfConfig config = {});

  // Returns false (and counts it) for a command older than or as old as the previous one, or
  // with a non-finite value.
  bool on_command(const msg::VehicleCommand& command);
  // Predicts to the sample's stamp and updates with it; false (counted) when the stamp is not
  // after the previous one or a value is not finite. The first accepted sample initializes.
  bool on_eskf(const msg::Pva& pva);
  // The estimate at the last ESKF stamp; false before the first ESKF sample.
  bool output(msg::LocalizationOutput* out) const;

  // The steps themselves (the benchmark and tests call them directly).
  void initialize(const Measurement& z, double yaw_rate = 0.0, double acceleration = 0.0);
  void predict(double dt, const Inputs& u);
  void update(const Measurement& z);

  bool initialized() const { return initialized_; }
  const State& state() const { return x_; }
  const Covariance& covariance() const { return P_; }
  TimeNs time() const { return t_; }
  const ControlEkfCounters& counters() const { return counters_; }
  const TruckModel& model() const { return model_; }
  const ControlEkfConfig& config() const { return config_; }

 private:
  struct StampedCommand {
    TimeNs stamp;
    Inputs u;
  };
  void predict_to(TimeNs t);

  TruckModel model_;
  ControlEkfConfig config_;
  State x_ = State::Zero();
  Covariance P_ = Covariance::Identity();
  TimeNs t_ = 0;
  bool initialized_ = false;
  std::deque<StampedCommand> commands_;
  TimeNs last_command_stamp_ = 0;
  bool have_command_ = false;
  ControlEkfCounters counters_;
  // Carried from the latest ESKF sample into the output.
  double z_ = 0.0, roll_ = 0.0, pitch_ = 0.0;
  msg::LocalizationStatus eskf_status_ = msg::STATUS_OK;
  std::string frame_id_ = "utm";
};

// One Euler step of the discrete model from `x` with inputs `u`; `F` (optional) receives the
// state Jacobian and `G` (optional) the Jacobian by the inputs (steer, a_cmd).
State propagate(const TruckModel& model, const State& x, const Inputs& u, double dt, Covariance* F = nullptr,
                Eigen::Matrix<double, 6, 2>* G = nullptr);

// Heading (yaw, counter-clockwise from east) and roll, pitch of a body-to-world quaternion (ZYX).
void quaternion_to_rpy(const msg::Quaternion& q, double* roll, double* pitch, double* yaw);
msg::Quaternion rpy_to_quaternion(double roll, double pitch, double yaw);
// The ESKF sample as the measurement: position, horizontal speed, heading.
// With use_course, the heading is the direction of the horizontal velocity when the speed is at
// least course_min_speed.
Measurement measurement_from(const msg::Pva& pva, bool use_course = false, double course_min_speed = 3.0);
using milepost::wrap_angle;

}  // namespace milepost::control_ekf
