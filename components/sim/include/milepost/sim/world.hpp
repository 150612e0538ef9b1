#pragma once
// The simulated world: road, terrain, roadside, objects and traffic, built from a scenario for
// either the mapping drive or the test drive (the scenario's changes applied only to the latter).
// Rays are cast against it by the LiDAR model.
#include <memory>
#include <string>
#include <vector>

#include "milepost/sim/scenario.hpp"
#include "milepost/sim/types.hpp"

namespace milepost::sim {

enum class Material : uint8_t {
  Asphalt,
  Concrete,
  PaintWhite,
  PaintYellow,
  BottsDot,     // raised ceramic marker, retroreflective
  WornPaint,
  Grass,
  Soil,
  Gravel,
  Metal,        // guardrails, poles, gantries, signs (sign faces are retroreflective)
  ConcreteBarrier,
  Vegetation,   // trees and bushes
  Building,
  Vehicle,
  SignFace,     // retroreflective
};
const char* material_name(Material m);

struct MaterialProperties {
  float reflectivity = 0.1f;  // Lambertian albedo at the LiDAR wavelength, 0..1
  float roughness = 0.5f;     // spread of per-point reflectivity (relative std dev)
  bool retroreflective = false;
};
// The table the intensity model and its tests use (one source of truth).
const MaterialProperties& material_properties(Material m);

struct Hit {
  double range = 0.0;
  Eigen::Vector3d point = Eigen::Vector3d::Zero();   // world
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  // world, unit, facing the ray
  Material material = Material::Asphalt;
  // Which object the ray hit: 0 = ground/road surface, grass; otherwise an object or vehicle id.
  uint32_t object_id = 0;
  bool is_traffic = false;
};

// A vehicle of the traffic, a box moving along the road.
struct TrafficVehicle {
  uint32_t id = 0;
  double length = 18.0, width = 2.6, height = 4.1;
  int lane = 0;
  // s(t) = s0 + speed * t_seconds (t from the clip start); lateral offset is the lane's center.
  double s0 = 0.0, speed = 25.0;
  double lateral = 0.0;
  // The vehicle exists only while s(t) is inside [s_begin, s_end] (occluders beside the ego
  // over their stretch); the whole road for ordinary traffic.
  double s_begin = -1e9, s_end = 1e9;
  bool is_truck = true;
};

enum class DriveKind { Mapping, Test };

struct WorldOptions {
  DriveKind drive = DriveKind::Test;
  // The static world (terrain, objects, markings) depends only on the scenario and the seed, so
  // build the mapping and the test world of a clip pair with the same seed; traffic depends on
  // the seed and the drive.
  uint64_t seed = 1;
  double length_m = 1000.0;
};

class World {
 public:
  virtual ~World() = default;
  static std::unique_ptr<World> build(const Scenario& scenario, const WorldOptions& options);

  virtual const LanePath& path() const = 0;
  // UTM of the road start (s = 0), for pictures and GNSS.
  virtual Eigen::Vector3d origin() const = 0;
  // Height of whatever a ray would hit looking straight down at (x, y), ignoring objects
  // and traffic (road, terrain, grass tops).
  virtual double surface_height(double x, double y) const = 0;
  // The first surface along origin + r * dir for r in (min_range, max_range]; `t_seconds` is
  // the time since the clip start (traffic moves). `dir` is a unit vector. Safe to call from
  // several threads at once.
  virtual bool raycast(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double min_range,
                       double max_range, double t_seconds, Hit& hit) const = 0;
  // All traffic of this drive: the vehicles in the other lanes and the occluders that drive
  // beside the truck (occlusion scenarios; those have a finite [s_begin, s_end]).
  virtual const std::vector<TrafficVehicle>& traffic() const = 0;
  // Ground material and reflectivity at a point of the road surface (for pictures and tests).
  virtual Material surface_material(double x, double y) const = 0;
};

}  // namespace milepost::sim
