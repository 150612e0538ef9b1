// Spinning LiDAR units: rig presets, the intensity model and the raw (not deskewed) merged scan.
#include "milepost/sim/lidar.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <stdexcept>
#include <thread>

#include "milepost/sim/truck.hpp"

namespace milepost::sim {
namespace {

constexpr double kDegToRad = M_PI / 180.0;

LidarUnit make_unit(const std::string& name, Eigen::Vector3d translation, Eigen::Vector3d rpy, int rings,
                    int steps, double min_el, double max_el, double fov_width) {
  LidarUnit u;
  u.name = name;
  u.translation = translation;
  u.rpy = rpy;
  u.rings = rings;
  u.azimuth_steps = steps;
  u.min_elevation_deg = min_el;
  u.max_elevation_deg = max_el;
  u.fov_width_deg = fov_width;
  return u;
}

// Counter-based random numbers (SplitMix64): a stream per (seed, stamp, unit, column), so the
// draws of a ray never depend on which thread cast it or in what order.
class RayRandom {
 public:
  explicit RayRandom(uint64_t key) : state_(key) {}
  static uint64_t mix(uint64_t z) {
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }
  uint64_t next() {
    state_ += 0x9e3779b97f4a7c15ULL;
    return mix(state_);
  }
  double uniform() { return static_cast<double>(next() >> 11) * (1.0 / 9007199254740992.0); }
  double normal() {
    // Box-Muller; 1 - u keeps the logarithm finite.
    const double u1 = 1.0 - uniform();
    const double u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
  }

 private:
  uint64_t state_;
};

Eigen::Matrix3d rotation_rpy(const Eigen::Vector3d& rpy) {
  return (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

double wrap_deg(double a) {
  a = std::fmod(a + 180.0, 360.0);
  if (a < 0) a += 360.0;
  return a - 180.0;
}

// Units report 8-bit intensity counts and points at about 1 mm (2^-10 m, far below the range
// noise); a power-of-two step also leaves the low mantissa bits zero, which compresses well.
float quantize(double v) { return static_cast<float>(std::round(v * 1024.0) / 1024.0); }

// One column of one unit: every ring fired at the same azimuth and time.
struct Column {
  int unit;
  int step;
};

struct UnitGeometry {
  Eigen::Matrix3d rotation;           // sensor -> body
  std::vector<double> sin_el, cos_el;  // per ring
};

}  // namespace

LidarRig LidarRig::preset(const std::string& name) {
  LidarRig rig;
  int rings = 0, steps = 0;
  if (name == "default") {
    rings = 32;
    steps = 1024;
  } else if (name == "paper") {
    rings = 128;
    steps = 2048;
  } else {
    throw std::invalid_argument("unknown LiDAR rig preset '" + name + "' (default, paper)");
  }
  // Roof units on the front corners of the cab, pitched 3 deg down so more rings reach the road;
  // side-panel units look sideways at the shoulders and the terrain beside the truck.
  const double pitch = 3.0 * kDegToRad;
  rig.units.push_back(make_unit("roof_left", {1.2, 1.1, 3.6}, {0.0, pitch, 0.0}, rings, steps, -25.0, 15.0, 360.0));
  rig.units.push_back(make_unit("roof_right", {1.2, -1.1, 3.6}, {0.0, pitch, 0.0}, rings, steps, -25.0, 15.0, 360.0));
  rig.units.push_back(
      make_unit("side_left", {-1.0, 1.3, 1.5}, {0.0, 0.0, M_PI / 2}, rings, steps, -45.0, 15.0, 200.0));
  rig.units.push_back(
      make_unit("side_right", {-1.0, -1.3, 1.5}, {0.0, 0.0, -M_PI / 2}, rings, steps, -45.0, 15.0, 200.0));
  return rig;
}

// Lambertian: received power ~ reflectivity * cos(incidence) / r^2. Like real units, the sensor
// reports a calibrated value that compensates most of the range and incidence loss, so what is
// left is a mild cos^0.2 and a soft range falloff; the gain puts fresh paint (albedo ~0.55) at
// ~100-200 and asphalt (~0.10) at ~10-30 on the road ahead of the truck (grazing incidence).
float intensity_model(Material m, double range, double cos_incidence, double noise) {
  const MaterialProperties& props = material_properties(m);
  const double c = std::clamp(cos_incidence, 0.0, 1.0);
  if (props.retroreflective) {
    // Retroreflectors send the beam back to the sensor at any incidence: the receiver saturates
    // and the return blooms; only the last few counts vary.
    if (c <= 0.02) return 0.0f;
    return static_cast<float>(std::clamp(255.0 - 6.0 * std::fabs(noise), 230.0, 255.0));
  }
  const double falloff = 1.0 / (1.0 + (range / 150.0) * (range / 150.0));
  const double mean = 300.0 * props.reflectivity * std::pow(c, 0.2) * falloff;
  const double value = mean * (1.0 + props.roughness * 0.5 * noise);
  return static_cast<float>(std::clamp(value, 0.0, 255.0));
}

Scan simulate_scan(const World& world, const LidarRig& rig, const std::vector<TruthState>& truth,
                   TimeNs stamp, TimeNs clip_start, uint64_t seed) {
  Scan scan;
  scan.stamp = stamp;
  if (truth.empty() || rig.units.empty() || rig.rate_hz <= 0) return scan;
  const TimeNs period = static_cast<TimeNs>(std::llround(1e9 / rig.rate_hz));

  std::vector<UnitGeometry> geometry(rig.units.size());
  std::vector<Column> columns;
  for (size_t u = 0; u < rig.units.size(); ++u) {
    const LidarUnit& unit = rig.units[u];
    UnitGeometry& g = geometry[u];
    g.rotation = rotation_rpy(unit.rpy);
    for (int r = 0; r < unit.rings; ++r) {
      const double el = unit.rings == 1 ? unit.min_elevation_deg
                                        : unit.min_elevation_deg + (unit.max_elevation_deg - unit.min_elevation_deg) *
                                                                       r / (unit.rings - 1);
      g.sin_el.push_back(std::sin(el * kDegToRad));
      g.cos_el.push_back(std::cos(el * kDegToRad));
    }
    for (int k = 0; k < unit.azimuth_steps; ++k) {
      const double az = 360.0 * k / unit.azimuth_steps;
      if (unit.fov_width_deg < 360.0 && std::fabs(wrap_deg(az - unit.fov_center_deg)) > unit.fov_width_deg / 2) continue;
      columns.push_back({static_cast<int>(u), k});
    }
  }

  // Blocks of columns handed out to the threads; each block's points go to its own slot, and the
  // slots are joined in order, so the output does not depend on scheduling.
  constexpr size_t kBlock = 64;
  const size_t blocks = (columns.size() + kBlock - 1) / kBlock;
  std::vector<std::vector<ScanPoint>> results(blocks);
  std::atomic<size_t> next_block{0};
  const double t_clip_start = static_cast<double>(clip_start) * 1e-9;

  auto work = [&] {
    Hit hit;
    for (size_t b = next_block++; b < blocks; b = next_block++) {
      std::vector<ScanPoint>& out = results[b];
      const size_t end = std::min(columns.size(), (b + 1) * kBlock);
      for (size_t ci = b * kBlock; ci < end; ++ci) {
        const Column col = columns[ci];
        const LidarUnit& unit = rig.units[col.unit];
        const UnitGeometry& g = geometry[col.unit];
        // The sweep covers (stamp - period, stamp]; the last column fires at the scan time.
        const TimeNs t = stamp - period + period * (col.step + 1) / unit.azimuth_steps;
        const TruthState pose = interpolate(truth, t);
        const Eigen::Matrix3d body_to_world = pose.orientation.toRotationMatrix();
        const Eigen::Matrix3d sensor_to_world = body_to_world * g.rotation;
        const Eigen::Vector3d origin = pose.position + body_to_world * unit.translation;
        const double t_world = static_cast<double>(t) * 1e-9 - t_clip_start;
        const float time_offset = static_cast<float>(static_cast<double>(t - stamp) * 1e-9);
        const double az = 2.0 * M_PI * col.step / unit.azimuth_steps;
        const double ca = std::cos(az), sa = std::sin(az);
        RayRandom rng(RayRandom::mix(seed ^ RayRandom::mix(static_cast<uint64_t>(stamp))) ^
                      RayRandom::mix((static_cast<uint64_t>(col.unit) << 32) | static_cast<uint64_t>(col.step)));
        for (int r = 0; r < unit.rings; ++r) {
          const Eigen::Vector3d dir_sensor(g.cos_el[r] * ca, g.cos_el[r] * sa, g.sin_el[r]);
          // Draw every number of the ray whether or not it returns, so one ray's fate never
          // shifts the noise of the next.
          const double u_drop = rng.uniform();
          const double n_range = rng.normal();
          const double n_intensity = rng.normal();
          const double n_material = rng.normal();
          const Eigen::Vector3d dir_world = sensor_to_world * dir_sensor;
          if (!world.raycast(origin, dir_world, unit.min_range, unit.max_range, t_world, hit)) continue;
          if (u_drop < unit.dropout) continue;
          const double range = hit.range + unit.range_noise * n_range;
          if (range < unit.min_range || range > unit.max_range) continue;
          const Eigen::Vector3d p = unit.translation + g.rotation * (dir_sensor * range);
          const double cos_inc = -dir_world.dot(hit.normal);
          float intensity = intensity_model(hit.material, range, std::fabs(cos_inc), n_material);
          if (!material_properties(hit.material).retroreflective) {
            intensity = static_cast<float>(
                std::clamp(intensity * (1.0 + unit.intensity_noise * n_intensity), 0.0, 255.0));
          }
          ScanPoint sp;
          sp.x = quantize(p.x());
          sp.y = quantize(p.y());
          sp.z = quantize(p.z());
          sp.intensity = std::round(intensity);
          sp.ring = static_cast<uint16_t>(r);
          sp.unit = static_cast<uint8_t>(col.unit);
          sp.time_offset = time_offset;
          sp.object_id = hit.object_id;
          sp.material = hit.material;
          out.push_back(sp);
        }
      }
    }
  };

  const unsigned hw = std::max(1u, std::thread::hardware_concurrency());
  const size_t n_threads = std::min<size_t>(std::min<unsigned>(hw, 8u), blocks);
  std::vector<std::thread> threads;
  for (size_t i = 1; i < n_threads; ++i) threads.emplace_back(work);
  work();
  for (auto& th : threads) th.join();

  size_t total = 0;
  for (const auto& r : results) total += r.size();
  scan.points.reserve(total);
  for (const auto& r : results) scan.points.insert(scan.points.end(), r.begin(), r.end());
  return scan;
}

}  // namespace milepost::sim
