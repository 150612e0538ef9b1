#pragma once
// The ESKF of the localization graph (DESIGN.md section 4): 100 Hz IMU prediction, LiDAR pose
// updates applied at their scan time, GNSS only to bootstrap. Pure: messages in, state out, no
// DDS, no threads, no wall clock; time comes from the stamps. It takes and returns plain structs;
// messages.hpp converts them from and to the IDL messages. The node (node/eskf_main.cpp) and the
// offline runner call the same methods.
//
//   eskf::Eskf filter(cfg);
//   filter.on_gnss(gnss_from_msg(fix));  filter.on_imu(imu_from_msg(imu));
//   filter.on_lidar_pose(lidar_pose_from_msg(pose));
//   eskf::PvaOutput out;
//   if (filter.output(&out)) publish(to_msg(out));   // the state at the newest IMU sample
//
// Delayed poses: every IMU step keeps its sample and the state and covariance after it for
// `history_s`. A pose stamped at t_s inside the history rewinds to the last state before t_s,
// replays the IMU samples with the pose applied at exactly t_s (the step that spans t_s is split
// there), and so ends with the state a filter fed in stamp order would have. A pose older than
// the history is rejected and counted; one newer than the newest IMU sample waits for it.
#include <Eigen/Geometry>

#include <array>
#include <cstdint>
#include <deque>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <milepost/msg/Localization.h>

#include "milepost/common/time.hpp"
#include "milepost/eskf/config.hpp"
#include "milepost/eskf/error_state.hpp"
#include "milepost/eskf/gnss.hpp"

namespace milepost::eskf {

struct EskfCounters {
  uint64_t imu_accepted = 0;
  uint64_t imu_rejected_invalid = 0;       // NaN / Inf
  uint64_t imu_rejected_duplicate = 0;     // same stamp as the previous sample
  uint64_t imu_rejected_out_of_order = 0;  // older than the previous sample
  uint64_t imu_gaps = 0;                   // steps longer than imu.max_dt_s
  uint64_t resets = 0;                     // steps longer than imu.reset_gap_s
  uint64_t lidar_received = 0;
  uint64_t lidar_accepted = 0;
  uint64_t lidar_accepted_horizontal = 0;  // of those, x/y/yaw alone: z/roll/pitch failed the gate
  uint64_t lidar_rejected_gate = 0;        // chi-square gate
  uint64_t lidar_rejected_too_old = 0;     // older than the history
  uint64_t lidar_rejected_future = 0;      // further ahead of the IMU than lidar.max_future_s
  uint64_t lidar_rejected_invalid = 0;     // NaN, bad quaternion, covariance not positive
  uint64_t lidar_rejected_status = 0;      // the localizer said LOST (or DEGRADED, if not accepted)
  uint64_t lidar_rejected_duplicate = 0;   // a second pose with the same stamp
  uint64_t lidar_before_start = 0;         // before the start (kept for it if use_lidar_pose)
  uint64_t lidar_after_apply_time = 0;     // arrived after its stamp + lidar.apply_delay_s (applied at once)
  uint64_t lidar_recoveries = 0;           // covariance widened after agreeing gate rejections in a row
  uint64_t lidar_held_for_start = 0;       // confident poses of a GNSS start held until enough agreed
  uint64_t delayed_updates = 0;            // updates that rewound the history
  uint64_t replayed_imu_steps = 0;
  uint64_t gnss_received = 0;
  uint64_t gnss_rejected_invalid = 0;      // no fix, NaN, outside UTM
  uint64_t gnss_after_start = 0;           // ignored: GNSS only bootstraps
  uint64_t speed_accepted = 0;             // measured speeds applied (speed.enabled)
  uint64_t speed_rejected = 0;             // before the start, older than the history, too slow, NaN

  uint64_t lidar_rejected() const {
    return lidar_rejected_gate + lidar_rejected_too_old + lidar_rejected_future + lidar_rejected_invalid +
           lidar_rejected_status + lidar_rejected_duplicate;
  }
  // (name, value) for /diagnostics.
  std::vector<std::pair<std::string, uint64_t>> named() const;
};

struct EskfStatus {
  msg::LocalizationStatus status = msg::STATUS_LOST;
  msg::StatusReason reason = msg::REASON_NOT_INITIALIZED;
  double time_since_lidar_s = 0.0;   // since the last accepted update (or the start)
  double position_std_m = 0.0;       // horizontal, largest axis
  double longitudinal_std_m = 0.0;   // along the heading
  double lateral_std_m = 0.0;        // across it
  double yaw_std_deg = 0.0;
};

// An IMU sample: angular rate (rad/s) and specific force (m/s^2) in the body frame.
struct ImuSample {
  TimeNs t = 0;
  Eigen::Vector3d angular_velocity = Eigen::Vector3d::Zero();
  Eigen::Vector3d linear_acceleration = Eigen::Vector3d::Zero();
};

// A LiDAR pose as the localizer reports it, at its scan time.
struct LidarPoseSample {
  TimeNs t = 0;
  msg::LocalizationStatus status = msg::STATUS_LOST;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // UTM; NaN when the localizer had none
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();  // as received, not normalized
  // Row-major over [x y z roll pitch yaw], in lidar.covariance_frame; a variance that is not
  // positive takes the configured default.
  std::array<double, 36> covariance{};
};

// A GNSS fix (only the start uses it).
struct GnssSample {
  TimeNs t = 0;
  bool has_fix = false;
  double latitude_deg = 0.0;
  double longitude_deg = 0.0;
  double altitude_m = 0.0;
  std::array<double, 9> position_covariance{};  // ENU, m^2, row-major; not positive: the default
};

// The state at the newest IMU sample, with what /localization/eskf carries beside it.
struct PvaOutput {
  TimeNs t = 0;
  uint64_t seq = 0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // UTM
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();             // world
  Eigen::Vector3d angular_velocity = Eigen::Vector3d::Zero();     // body, bias removed
  Eigen::Vector3d linear_acceleration = Eigen::Vector3d::Zero();  // body, bias removed
  Eigen::Matrix<double, 9, 9> covariance = Eigen::Matrix<double, 9, 9>::Zero();  // [dp dv dtheta]
  Eigen::Vector3d gyro_bias = Eigen::Vector3d::Zero();
  Eigen::Vector3d accel_bias = Eigen::Vector3d::Zero();
  EskfStatus status;
  uint64_t lidar_updates_accepted = 0;
  uint64_t lidar_updates_rejected = 0;
};

// How the filter was started.
enum class BootstrapSource { None, LidarPose, GnssCourse };

class Eskf {
 public:
  explicit Eskf(EskfConfig config = {});

  // Each returns true when the sample was used (a rejection is counted in counters()).
  bool on_imu(const ImuSample& imu);
  bool on_lidar_pose(const LidarPoseSample& pose);
  bool on_gnss(const GnssSample& fix);
  // A measured speed (m/s) at sensor time t, if speed.enabled.
  bool on_speed(TimeNs t, double speed_mps);

  // The same as on_imu and on_lidar_pose without the samples' checks and defaults. `cov` is over
  // [dp world, dtheta right] (6x6). `confident`: the localizer called the pose OK (unimodal, not
  // flat); only such poses can make the filter take a run of disagreeing poses as the truth
  // (LidarUpdateConfig::recover_after_rejections).
  bool on_imu(TimeNs t, const Eigen::Vector3d& gyro, const Eigen::Vector3d& accel);
  bool on_pose(TimeNs t, const Eigen::Vector3d& p, const Eigen::Matrix3d& R, const Matrix6d& cov,
               bool confident = true);

  // The state at the newest IMU sample; false before the start.
  bool output(PvaOutput* out) const;
  // The state at time t within the history (linear in position, geodesic in attitude): the
  // localizer's prior at a scan time. False outside the history or before the start.
  bool state_at(TimeNs t, NominalState* out) const;

  bool started() const { return !history_.empty(); }
  BootstrapSource bootstrap_source() const { return bootstrap_source_; }
  TimeNs time() const;                       // of the newest state; 0 before the start
  const NominalState& state() const;         // valid when started()
  const ErrorCovariance& covariance() const;
  EskfStatus status() const;
  const EskfCounters& counters() const { return counters_; }
  const EskfConfig& config() const { return config_; }
  double gate_nis() const { return gate_nis_; }
  // The UTM zone of the world frame (0 until the first fix or a configured zone).
  int utm_zone() const { return utm_zone_; }

  // Starts from a known state (tests, or a runner that knows where it is).
  void start(TimeNs t, const NominalState& x, const ErrorCovariance& P, const Eigen::Vector3d& gyro,
             const Eigen::Vector3d& accel);
  void reset();

 private:
  struct Step {
    TimeNs t = 0;
    Eigen::Vector3d gyro, accel;  // the raw sample at t
    NominalState x;
    ErrorCovariance P;
  };
  // Held: a confident pose of an unconfirmed GNSS start, kept out until enough agree.
  enum class Outcome { Pending, Accepted, AcceptedHorizontal, Rejected, Held };
  static bool accepted(Outcome o) { return o == Outcome::Accepted || o == Outcome::AcceptedHorizontal; }
  struct PoseMeasurement {
    TimeNs t = 0;
    Eigen::Vector3d p;
    Eigen::Matrix3d R;
    Matrix6d cov;
    bool confident = true;      // status OK at the localizer
    Outcome outcome = Outcome::Pending;
    std::optional<bool> gated;  // decided when first applied, kept when the history replays it
    bool recovery = false;      // the first pose after agreeing rejections: widens the covariance
    bool held = false;          // decided when first applied: waits for the start's agreement
    bool prior_degraded = false;  // the filter's covariance was DEGRADED's when it was applied
  };
  struct StartOffset {
    TimeNs t = 0;
    Eigen::Vector2d d;          // horizontal pose minus the filter's position at its stamp
    Eigen::Matrix2d cov;        // the pose's horizontal covariance
    Eigen::Matrix2d velocity_cov;  // the filter's horizontal velocity covariance then
  };
  struct Fix {
    TimeNs t = 0;
    Eigen::Vector3d p;          // UTM
    double h_std = 0, v_std = 0;
  };

  Step advance(const Step& from, TimeNs t, const Eigen::Vector3d& gyro, const Eigen::Vector3d& accel);
  void apply(PoseMeasurement& m, NominalState& x, ErrorCovariance& P);
  void set_outcome(PoseMeasurement& m, Outcome o);
  bool hold_for_start_agreement(const PoseMeasurement& m, const NominalState& x, const ErrorCovariance& P);
  void trim();
  static bool covariance_degraded(const NominalState& x, const ErrorCovariance& P, const StatusConfig& c);
  int confident_poses_since_degraded() const;  // in the history; INT_MAX when none was degraded
  bool use_pose(const PoseMeasurement& m);
  void replay_from(TimeNs t);  // recomputes every step after the last state before t
  void release_held_poses(TimeNs t);
  bool try_bootstrap(TimeNs t, const Eigen::Vector3d& gyro, const Eigen::Vector3d& accel);
  std::optional<Matrix6d> measurement_covariance(const std::array<double, 36>& reported, const Eigen::Matrix3d& R) const;
  TimeNs last_accepted_time() const;
  ProcessNoise noise() const;
  bool lidar_offset_on() const;  // the persistent LiDAR error z is modelled
  bool speed_scale_on() const;   // the wheel-speed scale k is estimated

  EskfConfig config_;
  double gate_nis_ = 0.0;
  double gate_nis_horizontal_ = 0.0;  // 3 dof
  EskfCounters counters_;
  std::deque<Step> history_;
  std::deque<PoseMeasurement> measurements_;  // by stamp, within the history (or pending)
  std::deque<std::pair<TimeNs, double>> speeds_;  // measured speeds by stamp, within the history
  std::optional<TimeNs> last_imu_t_;
  TimeNs start_t_ = 0;
  // A confident pose (status OK at the localizer) has been accepted since the start: until then
  // the filter holds what GNSS and flat or multi-modal poses gave it, which may be a wrong mode
  // along the road however small its covariance has become, and says DEGRADED.
  bool confirmed_ = false;
  std::optional<TimeNs> accepted_before_history_;
  BootstrapSource bootstrap_source_ = BootstrapSource::None;
  uint64_t output_seq_ = 0;
  // Bootstrap inputs.
  int utm_zone_ = 0;
  std::deque<Fix> fixes_;
  std::deque<PoseMeasurement> start_poses_;
  std::deque<PoseMeasurement> held_;  // waiting for their apply time, by stamp
  std::deque<Eigen::Vector3d> rejected_innovations_;  // position innovations of the rejections in a row
  std::deque<StartOffset> start_offsets_;             // the last confident poses of an unconfirmed GNSS start
  int ungated_left_ = 0;                              // poses still applied without the gate after a recovery
};

}  // namespace milepost::eskf
