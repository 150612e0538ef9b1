#pragma once
// Plain value types shared by the simulator's parts. World frame = UTM zone 14N, ENU, metres,
// double; body frame = FLU; yaw counter-clockwise from east (DESIGN.md section 3).
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

namespace milepost::sim {

using TimeNs = int64_t;

// A point on a road, in the road's own coordinates: s along the reference line (m from the
// clip start), d to the left of it (m).
struct RoadCoord {
  double s = 0.0;
  double d = 0.0;
};

// The road reference line at some s: where it is, where it points, how it tilts.
struct RoadFrame {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // world, on the road surface
  double heading = 0.0;                                // yaw of the tangent, rad
  double curvature = 0.0;                              // 1/m, left positive
  double grade = 0.0;                                  // dz/ds
  double superelevation = 0.0;                         // bank angle, rad, left side up positive
};

// The path the ego truck drives along: lanes of the road in driving direction. The truck and its
// controller only need this, not the whole world.
class LanePath {
 public:
  virtual ~LanePath() = default;
  virtual double length() const = 0;
  // The road frame at s; `lateral` offsets it to the left (lane centers are at fixed offsets).
  virtual RoadFrame frame_at(double s, double lateral) const = 0;
  // Lateral offset of the center of lane `lane` (0 = rightmost lane of the driving direction).
  virtual double lane_center(int lane) const = 0;
  virtual int lane_count() const = 0;
  // Closest road coordinate to a world point (x, y).
  virtual RoadCoord project(double x, double y) const = 0;
};

// One true state of the ego truck (100 Hz), what the ground truth and the sensors derive from.
struct TruthState {
  TimeNs t = 0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();     // base_link in world
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();  // body -> world
  Eigen::Vector3d velocity_body = Eigen::Vector3d::Zero();        // m/s, FLU
  Eigen::Vector3d angular_velocity_body = Eigen::Vector3d::Zero();  // rad/s
  Eigen::Vector3d acceleration_body = Eigen::Vector3d::Zero();    // m/s^2, kinematic (no gravity)
  double steering_angle = 0.0;  // front road-wheel angle, rad
  double odometer = 0.0;        // m
  double s = 0.0;               // road coordinate of the truck
};

// What the VCU reports at 50 Hz.
struct CommandSample {
  TimeNs t = 0;
  double steering_command = 0.0;      // rad, road wheel
  double acceleration_command = 0.0;  // m/s^2
  double measured_speed = 0.0;        // m/s
  double measured_steering_angle = 0.0;  // rad
};

}  // namespace milepost::sim
