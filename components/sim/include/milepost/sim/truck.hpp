#pragma once
// The true truck: a dynamic bicycle model with tyre cornering stiffness, steering actuator lag
// and dead time, powertrain lag and road grade, driven by a lane-keeping and speed controller
// (lane changes at scheduled places). Deliberately richer than the Control EKF's model, so
// identifying that model from the commands is a real identification.
#include <vector>

#include "milepost/sim/types.hpp"

namespace milepost::sim {

struct TruckParams {
  double mass_kg = 20000.0;
  double yaw_inertia = 1.6e5;        // kg m^2
  double wheelbase_m = 5.9;
  double cg_to_front_m = 2.6;
  double cornering_front = 3.0e5;    // N/rad, axle
  double cornering_rear = 6.0e5;     // N/rad, axle
  double steering_lag_s = 0.15;      // first-order actuator
  double steering_delay_s = 0.06;    // dead time
  double max_steering_rad = 0.5;
  double powertrain_lag_s = 0.5;
  double max_accel = 1.5, max_decel = -4.0;
  double drag_coefficient = 0.35;    // aerodynamic, N / (m/s)^2 / 1000 kg-ish scale, see truck.cpp
  // Drag = 0.5 rho drag_coefficient frontal_area v^2 (drag_coefficient
  // is the Cd), rolling resistance = rolling_resistance m g, body roll on its suspension.
  double frontal_area_m2 = 10.0;
  double rolling_resistance = 0.006;
  double roll_gradient = 0.003;      // rad of body roll per m/s^2 of lateral acceleration
  double roll_lag_s = 0.4;
};

struct DriveSpec {
  double speed_mps = 30.0;           // target
  int start_lane = 0;
  // Lane changes: at each s, move to the given lane.
  std::vector<std::pair<double, int>> lane_changes;
  double start_s = 0.0;
  double end_s = 0.0;                // 0: the path's length minus a margin
  TimeNs start_time = 1700000000LL * 1000000000LL;  // sensor time of the first state
  uint64_t seed = 1;                 // small driver noise (steering jitter, speed wander)
  double lane_change_duration_s = 4.0;  // smooth lateral transition at the target speed
  double steering_jitter_rad = 0.0008;  // std dev of the driver's slow steering noise
  double speed_wander_mps = 0.2;        // std dev of the driver's slow speed wander
};

struct DriveLog {
  std::vector<TruthState> truth;       // 100 Hz
  std::vector<CommandSample> commands;  // 50 Hz
};

// Simulates the drive along `path` at 1 kHz internally; deterministic for a given seed.
DriveLog simulate_drive(const LanePath& path, const TruckParams& truck, const DriveSpec& spec);

// The truth at any time by interpolation (position linear, orientation slerp); clamps at the
// ends. `log` must be sorted by time.
TruthState interpolate(const std::vector<TruthState>& log, TimeNs t);

}  // namespace milepost::sim
