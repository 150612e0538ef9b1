// The LiDAR model against small hand-made worlds: a scan's shape matches the rig, points lie on
// the surfaces they hit, intensities follow the material table, retroreflectors saturate, ego
// motion shows in the raw body-frame points, and the same seed gives the same scan.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <optional>
#include <tuple>

#include "milepost/sim/lidar.hpp"
#include "milepost/sim/truck.hpp"

namespace milepost::sim {
namespace {

constexpr TimeNs kStart = 1700000000LL * 1000000000LL;
const Eigen::Vector3d kOrigin(620000.0, 3460000.0, 180.0);  // real UTM values: precision bugs show
constexpr double kYaw = 0.3;

class NoPath : public LanePath {
 public:
  double length() const override { return 1000.0; }
  RoadFrame frame_at(double, double) const override { return {}; }
  double lane_center(int lane) const override { return 3.66 * lane; }
  int lane_count() const override { return 2; }
  RoadCoord project(double, double) const override { return {}; }
};

// A flat ground at kOrigin.z: asphalt with a painted stripe every 3.66 m across the driving
// direction's left axis, or all one material; optionally a wall across the road ahead, or a
// world where every ray hits at 30 m.
class TestWorld : public World {
 public:
  enum class Kind { Ground, Wall, Everywhere };
  explicit TestWorld(Kind kind, std::optional<Material> uniform = std::nullopt) : kind_(kind), uniform_(uniform) {}

  const LanePath& path() const override { return path_; }
  Eigen::Vector3d origin() const override { return kOrigin; }
  double surface_height(double, double) const override { return kOrigin.z(); }
  const std::vector<TrafficVehicle>& traffic() const override { return traffic_; }
  Material surface_material(double x, double y) const override {
    if (uniform_) return *uniform_;
    const Eigen::Vector2d left(-std::sin(kYaw), std::cos(kYaw));
    const double d = (Eigen::Vector2d(x, y) - kOrigin.head<2>()).dot(left);
    const double m = std::fmod(std::fabs(d), 3.66);
    return m < 0.15 ? Material::PaintWhite : Material::Asphalt;
  }
  bool raycast(const Eigen::Vector3d& o, const Eigen::Vector3d& dir, double min_range, double max_range, double,
               Hit& hit) const override {
    double r = -1;
    Eigen::Vector3d n;
    if (kind_ == Kind::Everywhere) {
      r = 30.0;
      n = -dir;
    } else if (kind_ == Kind::Wall) {
      const Eigen::Vector3d fwd(std::cos(kYaw), std::sin(kYaw), 0.0);
      const double denom = dir.dot(fwd);
      if (denom <= 1e-9) return false;
      r = (wall_distance - (o - kOrigin).dot(fwd)) / denom;
      n = -fwd;
    } else {
      if (dir.z() >= -1e-9) return false;
      r = (kOrigin.z() - o.z()) / dir.z();
      n = Eigen::Vector3d::UnitZ();
    }
    if (r <= min_range || r > max_range) return false;
    hit.range = r;
    hit.point = o + r * dir;
    hit.normal = n;
    hit.material = uniform_ ? *uniform_ : surface_material(hit.point.x(), hit.point.y());
    hit.object_id = 0;
    return true;
  }

  double wall_distance = 60.0;  // from kOrigin along the driving direction

 private:
  Kind kind_;
  std::optional<Material> uniform_;
  NoPath path_;
  std::vector<TrafficVehicle> traffic_;
};

// 100 Hz along the driving direction at `speed`, passing kOrigin at `pass_time`.
std::vector<TruthState> straight_truth(double speed, TimeNs pass_time) {
  std::vector<TruthState> truth;
  const Eigen::Vector3d fwd(std::cos(kYaw), std::sin(kYaw), 0.0);
  for (int i = 0; i <= 300; ++i) {
    TruthState s;
    s.t = kStart + i * 10000000LL;
    const double dt = static_cast<double>(s.t - pass_time) * 1e-9;
    s.position = kOrigin + fwd * speed * dt;
    s.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(kYaw, Eigen::Vector3d::UnitZ()));
    s.velocity_body = Eigen::Vector3d(speed, 0, 0);
    s.odometer = speed * static_cast<double>(s.t - kStart) * 1e-9;
    truth.push_back(s);
  }
  return truth;
}

constexpr TimeNs kStamp = kStart + 1000000000LL;  // 1 s into the truth

LidarRig quiet(LidarRig rig, bool no_range_noise = false) {
  for (auto& u : rig.units) {
    u.dropout = 0.0;
    if (no_range_noise) u.range_noise = 0.0;
  }
  return rig;
}

double wrap_deg(double a) {
  a = std::fmod(a + 180.0, 360.0);
  if (a < 0) a += 360.0;
  return a - 180.0;
}

Eigen::Matrix3d unit_rotation(const LidarUnit& u) {
  return (Eigen::AngleAxisd(u.rpy.z(), Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(u.rpy.y(), Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(u.rpy.x(), Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

TEST(LidarRig, PresetsHaveFourUnitsOfTheirSize) {
  const LidarRig d = LidarRig::preset("default");
  const LidarRig p = LidarRig::preset("paper");
  ASSERT_EQ(d.units.size(), 4u);
  ASSERT_EQ(p.units.size(), 4u);
  for (const auto& u : d.units) {
    EXPECT_EQ(u.rings, 32);
    EXPECT_EQ(u.azimuth_steps, 1024);
  }
  for (const auto& u : p.units) {
    EXPECT_EQ(u.rings, 128);
    EXPECT_EQ(u.azimuth_steps, 2048);
  }
  EXPECT_GT(d.units[0].translation.z(), 3.0);  // roof
  EXPECT_LT(d.units[2].translation.z(), 2.0);  // side panel
  EXPECT_THROW(LidarRig::preset("nonsense"), std::invalid_argument);
}

TEST(LidarScan, PointCountAndFieldOfViewMatchTheRig) {
  const TestWorld world(TestWorld::Kind::Everywhere, Material::Concrete);
  const LidarRig rig = quiet(LidarRig::preset("default"));
  const Scan scan = simulate_scan(world, rig, straight_truth(25.0, kStamp), kStamp, kStart, 7);
  EXPECT_EQ(scan.stamp, kStamp);
  std::vector<size_t> count(rig.units.size(), 0);
  std::vector<double> az_min(rig.units.size(), 1e9), az_max(rig.units.size(), -1e9);
  std::vector<double> el_min(rig.units.size(), 1e9), el_max(rig.units.size(), -1e9);
  std::vector<int> ring_max(rig.units.size(), -1);
  for (const auto& p : scan.points) {
    ASSERT_LT(p.unit, rig.units.size());
    const LidarUnit& u = rig.units[p.unit];
    ++count[p.unit];
    EXPECT_LE(p.time_offset, 0.0f);
    EXPECT_GT(p.time_offset, -0.1f - 1e-6f);
    const Eigen::Vector3d s = unit_rotation(u).transpose() * (Eigen::Vector3d(p.x, p.y, p.z) - u.translation);
    const double az = std::atan2(s.y(), s.x()) * 180.0 / M_PI;
    const double el = std::atan2(s.z(), s.head<2>().norm()) * 180.0 / M_PI;
    az_min[p.unit] = std::min(az_min[p.unit], az);
    az_max[p.unit] = std::max(az_max[p.unit], az);
    el_min[p.unit] = std::min(el_min[p.unit], el);
    el_max[p.unit] = std::max(el_max[p.unit], el);
    ring_max[p.unit] = std::max<int>(ring_max[p.unit], p.ring);
  }
  for (size_t i = 0; i < rig.units.size(); ++i) {
    const LidarUnit& u = rig.units[i];
    size_t columns = 0;
    for (int k = 0; k < u.azimuth_steps; ++k) {
      if (u.fov_width_deg >= 360.0 || std::fabs(wrap_deg(360.0 * k / u.azimuth_steps - u.fov_center_deg)) <= u.fov_width_deg / 2) {
        ++columns;
      }
    }
    EXPECT_EQ(count[i], columns * static_cast<size_t>(u.rings)) << u.name;
    if (u.fov_width_deg >= 360.0) {
      EXPECT_EQ(columns, static_cast<size_t>(u.azimuth_steps));
      EXPECT_NEAR(az_max[i] - az_min[i], 360.0, 1.0) << u.name;
    } else {
      EXPECT_NEAR(az_max[i] - az_min[i], u.fov_width_deg, 360.0 / u.azimuth_steps + 1e-3) << u.name;
      EXPECT_NEAR(static_cast<double>(columns), u.fov_width_deg / 360.0 * u.azimuth_steps, 1.5) << u.name;
    }
    EXPECT_NEAR(el_min[i], u.min_elevation_deg, 0.01) << u.name;
    EXPECT_NEAR(el_max[i], u.max_elevation_deg, 0.01) << u.name;
    EXPECT_EQ(ring_max[i], u.rings - 1);
  }
}

TEST(LidarScan, DropoutRemovesTheConfiguredShare) {
  const TestWorld world(TestWorld::Kind::Everywhere, Material::Concrete);
  LidarRig rig = LidarRig::preset("default");
  size_t rays = 0;
  for (auto& u : rig.units) u.dropout = 0.1;
  const Scan all = simulate_scan(world, quiet(rig), straight_truth(25.0, kStamp), kStamp, kStart, 7);
  rays = all.points.size();
  const Scan some = simulate_scan(world, rig, straight_truth(25.0, kStamp), kStamp, kStart, 7);
  EXPECT_NEAR(static_cast<double>(some.points.size()) / static_cast<double>(rays), 0.9, 0.01);
}

TEST(LidarScan, PointsLieOnTheGroundWithinRangeNoise) {
  const TestWorld world(TestWorld::Kind::Ground);
  const LidarRig rig = quiet(LidarRig::preset("default"));
  const auto truth = straight_truth(30.0, kStamp);
  const Scan scan = simulate_scan(world, rig, truth, kStamp, kStart, 3);
  ASSERT_GT(scan.points.size(), 50000u);
  const double sigma = rig.units[0].range_noise;
  double sum_sq = 0;
  for (const auto& p : scan.points) {
    // Back to the world with the truth at the point's own time.
    const TimeNs t = kStamp + static_cast<TimeNs>(std::llround(static_cast<double>(p.time_offset) * 1e9));
    const TruthState pose = interpolate(truth, t);
    const Eigen::Vector3d w = pose.position + pose.orientation * Eigen::Vector3d(p.x, p.y, p.z);
    const double dz = w.z() - kOrigin.z();
    ASSERT_LT(std::fabs(dz), 6 * sigma + 1e-3) << "unit " << int(p.unit) << " ring " << p.ring;
    sum_sq += dz * dz;
  }
  // The vertical error is the range error times |dir.z| <= 1.
  EXPECT_LT(std::sqrt(sum_sq / static_cast<double>(scan.points.size())), sigma);
}

TEST(LidarScan, MeanIntensityFollowsTheMaterialReflectivity) {
  const LidarRig rig = quiet(LidarRig::preset("default"));
  const auto truth = straight_truth(0.0, kStamp);
  std::map<Material, double> mean;
  for (Material m : {Material::Asphalt, Material::Concrete, Material::PaintWhite, Material::Grass}) {
    const TestWorld world(TestWorld::Kind::Ground, m);
    const Scan scan = simulate_scan(world, rig, truth, kStamp, kStart, 5);
    double sum = 0;
    for (const auto& p : scan.points) sum += p.intensity;
    mean[m] = sum / static_cast<double>(scan.points.size());
  }
  for (const auto& [m, v] : mean) {
    const double ratio = v / mean[Material::Asphalt];
    const double expected = material_properties(m).reflectivity / material_properties(Material::Asphalt).reflectivity;
    EXPECT_NEAR(ratio, expected, 0.1 * expected) << material_name(m);
  }
  // Same geometry, so the ordering is the reflectivity ordering.
  EXPECT_GT(mean[Material::PaintWhite], mean[Material::Concrete]);
  EXPECT_GT(mean[Material::Concrete], mean[Material::Asphalt]);
}

TEST(LidarScan, PaintAndAsphaltReadInTheirTypicalRanges) {
  // A return from the road 15 m ahead of a roof unit: grazing incidence.
  const double cos_inc = 3.6 / std::hypot(15.0, 3.6);
  const float paint = intensity_model(Material::PaintWhite, 15.0, cos_inc, 0.0);
  const float asphalt = intensity_model(Material::Asphalt, 15.0, cos_inc, 0.0);
  EXPECT_GE(paint, 100.0f);
  EXPECT_LE(paint, 200.0f);
  EXPECT_GE(asphalt, 10.0f);
  EXPECT_LE(asphalt, 30.0f);
  // Lambertian: a surface seen face-on reads brighter than the same at a graze, and far dimmer.
  EXPECT_GT(intensity_model(Material::Concrete, 15.0, 1.0, 0.0), intensity_model(Material::Concrete, 15.0, 0.2, 0.0));
  EXPECT_GT(intensity_model(Material::Concrete, 10.0, 1.0, 0.0), intensity_model(Material::Concrete, 100.0, 1.0, 0.0));
}

TEST(LidarScan, RetroreflectiveMarkersSaturate) {
  for (Material m : {Material::BottsDot, Material::SignFace}) {
    if (!material_properties(m).retroreflective) continue;
    const TestWorld world(TestWorld::Kind::Ground, m);
    const Scan scan = simulate_scan(world, quiet(LidarRig::preset("default")), straight_truth(0.0, kStamp), kStamp,
                                    kStart, 5);
    ASSERT_FALSE(scan.points.empty());
    double sum = 0;
    float lo = 255;
    for (const auto& p : scan.points) {
      sum += p.intensity;
      lo = std::min(lo, p.intensity);
      EXPECT_LE(p.intensity, 255.0f);
    }
    EXPECT_GT(sum / static_cast<double>(scan.points.size()), 245.0) << material_name(m);
    EXPECT_GE(lo, 230.0f) << material_name(m);
  }
  EXPECT_GE(intensity_model(Material::BottsDot, 80.0, 0.1, 2.0), 230.0f);
}

TEST(LidarScan, EgoMotionShiftsRawPointsByVelocityTimesTimeOffset) {
  TestWorld world(TestWorld::Kind::Wall, Material::Concrete);
  world.wall_distance = 40.0;
  const LidarRig rig = quiet(LidarRig::preset("default"), true);
  const double v = 30.0;
  // Both trucks are at kOrigin at the scan time; the moving one was behind it earlier.
  const Scan still = simulate_scan(world, rig, straight_truth(0.0, kStamp), kStamp, kStart, 9);
  const Scan moving = simulate_scan(world, rig, straight_truth(v, kStamp), kStamp, kStart, 9);
  std::map<std::tuple<int, int, float>, const ScanPoint*> by_ray;
  for (const auto& p : still.points) by_ray[{p.unit, p.ring, p.time_offset}] = &p;
  size_t compared = 0;
  double max_err = 0, max_shift = 0;
  for (const auto& p : moving.points) {
    auto it = by_ray.find({p.unit, p.ring, p.time_offset});
    if (it == by_ray.end()) continue;
    // The wall is across the driving direction: body x moves by -v * time_offset exactly.
    const double shift = static_cast<double>(p.x) - it->second->x;
    max_err = std::max(max_err, std::fabs(shift + v * p.time_offset));
    max_shift = std::max(max_shift, std::fabs(shift));
    ++compared;
  }
  EXPECT_GT(compared, 20000u);
  EXPECT_LT(max_err, 2e-3);    // float body coordinates
  EXPECT_GT(max_shift, 2.5);   // most of v * 0.1 s
}

TEST(LidarScan, SameSeedSameScanOtherSeedOtherNoise) {
  const TestWorld world(TestWorld::Kind::Ground);
  const LidarRig rig = LidarRig::preset("default");
  const auto truth = straight_truth(30.0, kStamp);
  const Scan a = simulate_scan(world, rig, truth, kStamp, kStart, 11);
  const Scan b = simulate_scan(world, rig, truth, kStamp, kStart, 11);
  const Scan c = simulate_scan(world, rig, truth, kStamp, kStart, 12);
  ASSERT_EQ(a.points.size(), b.points.size());
  for (size_t i = 0; i < a.points.size(); ++i) {
    const ScanPoint& p = a.points[i];
    const ScanPoint& q = b.points[i];
    ASSERT_TRUE(p.x == q.x && p.y == q.y && p.z == q.z && p.intensity == q.intensity && p.ring == q.ring &&
                p.unit == q.unit && p.time_offset == q.time_offset && p.material == q.material)
        << "point " << i;
  }
  bool differs = a.points.size() != c.points.size();
  for (size_t i = 0; !differs && i < a.points.size(); ++i) differs = a.points[i].z != c.points[i].z;
  EXPECT_TRUE(differs);
}

TEST(LidarScan, StripesShowInTheIntensity) {
  const TestWorld world(TestWorld::Kind::Ground);
  const Scan scan = simulate_scan(world, quiet(LidarRig::preset("default")), straight_truth(0.0, kStamp), kStamp,
                                  kStart, 5);
  double paint = 0, asphalt = 0;
  size_t n_paint = 0, n_asphalt = 0;
  for (const auto& p : scan.points) {
    if (p.material == Material::PaintWhite) {
      paint += p.intensity;
      ++n_paint;
    } else {
      asphalt += p.intensity;
      ++n_asphalt;
    }
  }
  ASSERT_GT(n_paint, 100u);
  ASSERT_GT(n_asphalt, 100u);
  EXPECT_GT(paint / static_cast<double>(n_paint), 3.0 * asphalt / static_cast<double>(n_asphalt));
}

}  // namespace
}  // namespace milepost::sim
