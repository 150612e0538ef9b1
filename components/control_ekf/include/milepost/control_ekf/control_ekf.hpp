#pragma once
// The Control EKF (DESIGN.md section 4): a small EKF over the truck model that takes the steering
// and acceleration commands as inputs and the ESKF's position, speed and heading as its
// measurement, so downstream control gets a smooth estimate that does not lag the truck: the
// commands say what the truck is about to do before the sensors see it.
//
// State (x, y, v, psi, r, a, beta): world position (UTM ENU, m), speed (m/s), heading (the body's
// yaw, rad, counter-clockwise from east), yaw rate (rad/s), longitudinal acceleration (m/s^2), and
// the sideslip (rad): the truck moves along its course psi + beta, not along its body, and a
// loaded truck's course differs from its yaw by tenths of a degree in a curve or a lane change.
// Discrete model, Euler steps of at most max_step_s:
//   x += v cos(psi + beta) dt, y += v sin(psi + beta) dt, v += a dt, psi += r dt,
//   r += r_dot(v, r, a, steer, a_cmd) dt,  a += a_dot(...) dt      (TruckModel),  beta a random walk
// Process noise enters through the inputs (white noise on the steering and acceleration
// commands, mapped by the model's input Jacobian), plus a small noise on every state.
// Measurements, per ESKF sample: position, speed, yaw, its yaw rate and (above course_min_speed_mps)
// the direction of its velocity, psi + beta.
//
// The ESKF's samples are not independent measurements of the truth: their error changes over
// seconds (shared LiDAR fixes, INS drift), so a hundred a second average nothing away. The filter
// tracks the ESKF with the noise of its sample-to-sample jitter (small: its output stays on the
// ESKF's in curves and lane changes) and publishes its own covariance, which describes how far it
// may be from the ESKF's track, plus the ESKF's covariance of (x, y, v, psi), which describes how
// far that track is from the truth.
//
// Pure: no DDS, no threads, no wall clock; plain structs in and out (messages.hpp converts them
// from and to the IDL messages). The node and the offline runner feed it in stamp order:
// on_command() for /vehicle/command, on_eskf() for /localization/eskf (predict to its stamp, then
// update), output() for /localization/output.
#include "milepost/common/angles.hpp"
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <deque>
#include <string>

#include <milepost/msg/Localization.h>

#include "milepost/common/config.hpp"
#include "milepost/control_ekf/truck_model.hpp"

namespace milepost::control_ekf {

using TimeNs = int64_t;
constexpr int kStates = 7;
using State = Eigen::Matrix<double, kStates, 1>;
using Covariance = Eigen::Matrix<double, kStates, kStates>;
using InputJacobian = Eigen::Matrix<double, kStates, 2>;
// The published covariance: (x, y, v, psi, r, a), as in LocalizationOutput.
using OutputCovariance = Eigen::Matrix<double, 6, 6>;
enum StateIndex { kX = 0, kY, kV, kPsi, kR, kA, kBeta };

struct ControlEkfConfig {
  // Measurement noise (std dev) of one ESKF sample: its white part only, the jitter from sample
  // to sample. The ESKF's error itself changes over seconds (successive samples share their LiDAR
  // fixes and their INS drift) and averaging a hundred samples a second does not reduce it: the
  // filter tracks the ESKF with this noise and adds the ESKF's covariance to its own in what it
  // publishes (see output()).
  double position_sigma_m = 0.002;
  double speed_sigma_mps = 0.01;
  double heading_sigma_rad = 0.0001;
  // The ESKF's yaw rate (its bias-corrected gyro, turned into the heading's rate) is a measurement
  // of r with this noise; 0: not used (r from the model and the heading alone).
  double yaw_rate_sigma_radps = 0.001;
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
  // The ESKF velocity's direction (psi + beta) as a measurement from this speed up, its white
  // noise, and the sideslip's random-walk density and initial std dev.
  double course_min_speed_mps = 3.0;
  double course_sigma_rad = 0.0005;
  double sideslip_noise = 0.003;  // rad / sqrt(s)
  double initial_sideslip_sigma = 0.01;
  double max_step_s = 0.01;
  // No command for this long: inputs are held, status DEGRADED (REASON_MEASUREMENT_TIMEOUT).
  double command_timeout_s = 0.5;
  // A position innovation larger than this re-initializes the filter (the ESKF jumped).
  double reset_distance_m = 5.0;
  // The published covariance is the ESKF's plus this factor times the filter's own, which is
  // that of its deviation from the ESKF. The noises above are set for the gains, and their
  // covariance overstates the deviation: on the 1000 m catalog clips the deviation's NEES against
  // it is 0.055-0.065 in heading (0.002-0.03 in position), and in urban the heading's share made
  // the output's NEES half the ESKF's. The factor changes no estimate.
  double deviation_covariance_scale = 0.06;
  static void describe(config::Schema<ControlEkfConfig>& s);
};

struct ControlEkfCounters {
  uint64_t commands = 0;
  uint64_t commands_rejected = 0;  // out of order, duplicate stamp or not finite
  uint64_t measurements = 0;
  uint64_t measurements_rejected = 0;
  uint64_t resets = 0;
};

// The measurement z = (x, y, v, psi[, r][, course]) and the ESKF's own covariance of (x, y, v, psi).
struct Measurement {
  TimeNs stamp = 0;
  double x = 0, y = 0, speed = 0, heading = 0;
  double yaw_rate = 0.0;
  bool has_yaw_rate = false;
  double course = 0.0;  // direction of the horizontal velocity
  bool has_course = false;
  Eigen::Matrix4d covariance = Eigen::Matrix4d::Zero();
  double roll = 0.0, pitch = 0.0;  // not measured: carried into the output
};

struct Inputs {
  double steer = 0.0;
  double a_cmd = 0.0;
};

// The commands at their stamp (/vehicle/command).
struct CommandSample {
  TimeNs t = 0;
  double steering_command = 0.0;      // rad, front road-wheel angle, left positive
  double acceleration_command = 0.0;  // m/s^2
};

// An ESKF sample (/localization/eskf): what the measurement and the output take from it.
struct EskfSample {
  TimeNs t = 0;
  std::string frame_id = "utm";
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();  // body to world
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();               // world
  Eigen::Vector3d angular_velocity = Eigen::Vector3d::Zero();       // body
  std::array<double, 81> covariance{};  // (position, velocity, attitude), row-major
  msg::LocalizationStatus status = msg::STATUS_OK;
};

// The estimate for downstream control (/localization/output).
struct ControlOutput {
  TimeNs t = 0;
  std::string frame_id = "utm";
  uint64_t seq = 0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // z and the attitude's roll and pitch: the ESKF's
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
  double speed = 0.0, heading = 0.0, yaw_rate = 0.0, acceleration = 0.0;
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Zero();  // (x, y, v, psi, r, a)
  msg::LocalizationStatus status = msg::STATUS_LOST;
  msg::StatusReason reason = msg::REASON_NONE;
};

class ControlEkf {
 public:
  ControlEkf(TruckModel model, ControlEkfConfig config = {});

  // Returns false (and counts it) for a command older than or as old as the previous one, or
  // with a non-finite value.
  bool on_command(const CommandSample& command);
  // Predicts to the sample's stamp and updates with it; false (counted) when the stamp is not
  // after the previous one or a value is not finite. The first accepted sample initializes.
  bool on_eskf(const EskfSample& pva);
  // The estimate at the last ESKF stamp; false before the first ESKF sample. Its covariance is
  // the filter's (its error about the ESKF's track) times deviation_covariance_scale plus the
  // ESKF's own on (x, y, v, psi).
  bool output(ControlOutput* out) const;
  // What output() publishes as the covariance.
  OutputCovariance published_covariance() const;

  // The steps themselves (the benchmark and tests call them directly).
  // The state from a measurement: beta from its course, when it has one.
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
  Eigen::Matrix4d eskf_covariance_ = Eigen::Matrix4d::Zero();
  msg::LocalizationStatus eskf_status_ = msg::STATUS_OK;
  bool eskf_ok_since_start_ = false;  // the ESKF has said OK since on_eskf() last (re)initialized
  std::string frame_id_ = "utm";
};

// One Euler step of the discrete model from `x` with inputs `u`; `F` (optional) receives the
// state Jacobian and `G` (optional) the Jacobian by the inputs (steer, a_cmd).
State propagate(const TruckModel& model, const State& x, const Inputs& u, double dt, Covariance* F = nullptr,
                InputJacobian* G = nullptr);

// Heading (yaw, counter-clockwise from east) and roll, pitch of a body-to-world quaternion (ZYX).
void quaternion_to_rpy(const Eigen::Quaterniond& q, double* roll, double* pitch, double* yaw);
Eigen::Quaterniond rpy_to_quaternion(double roll, double pitch, double yaw);
// The ESKF sample as the measurement: position, horizontal speed, yaw, the yaw's rate from the
// body angular velocity, the velocity's direction from course_min_speed on, and the ESKF's
// covariance of (x, y, v, psi) from its 9x9 (position, velocity, attitude in the world frame:
// psi's error is the attitude error about up).
Measurement measurement_from(const EskfSample& pva, double course_min_speed = 3.0);
using milepost::wrap_angle;

}  // namespace milepost::control_ekf
