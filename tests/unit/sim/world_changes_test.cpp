// The simulator's world between the two drives: each repavement and mowing only in its stretch of
// the test drive, what each change does, and the occluding traffic beside the ego.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "world_test_support.hpp"

namespace milepost::sim {
namespace {

using namespace testing;

// Compares the two drives' worlds on a grid over [s0, s1] x [-60, 60]: returns the number of
// differing samples; `inside` says which samples are expected to be able to differ.
struct Diff {
  int inside = 0, outside = 0;
};
Diff compare_worlds(const World& a, const World& b, double start, double end, double s0, double s1) {
  Diff diff;
  for (double s = s0; s < s1; s += 0.73) {
    for (double d = -60.0; d <= 60.0; d += 0.17) {
      const Eigen::Vector2d q = xy(a, s, d);
      const bool differ = a.surface_material(q.x(), q.y()) != b.surface_material(q.x(), q.y()) ||
                          std::abs(a.surface_height(q.x(), q.y()) - b.surface_height(q.x(), q.y())) > 1e-6;
      if (!differ) continue;
      if (s >= start - 1.0 && s <= end + 1.0) {
        ++diff.inside;
      } else {
        ++diff.outside;
      }
    }
  }
  return diff;
}

void expect_change_only_in_stretch(const std::string& name) {
  const Scenario sc = catalog(name);
  const auto map = build(sc, DriveKind::Mapping), test = build(sc, DriveKind::Test);
  const ChangeSpec& c = sc.changes.at(0);
  const Diff d = compare_worlds(*map, *test, c.start_m, c.end_m, 0.0, 1000.0);
  EXPECT_GT(d.inside, 100) << name;
  EXPECT_EQ(d.outside, 0) << name;
  // Raycasts agree outside the stretch too.
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  for (int i = 0; i < 3000; ++i) {
    const double s = i % 2 ? 100.0 + 150.0 * std::abs(U(rng)) : c.end_m + 40.0 + 50.0 * std::abs(U(rng));
    const Eigen::Vector3d o = map->path().frame_at(s, map->path().lane_center(0)).position + Eigen::Vector3d(0, 0, 3.5);
    const Eigen::Vector3d dir = Eigen::Vector3d(U(rng), U(rng), -0.05 - 0.4 * std::abs(U(rng))).normalized();
    Hit ha, hb;
    const bool fa = map->raycast(o, dir, 0.5, 30.0, 0.0, ha), fb = test->raycast(o, dir, 0.5, 30.0, 0.0, hb);
    const RoadCoord rc = fa ? map->path().project(ha.point.x(), ha.point.y()) : RoadCoord{};
    if (fa && rc.s > c.start_m - 2.0 && rc.s < c.end_m + 2.0) continue;
    ASSERT_EQ(fa, fb);
    if (fa) {
      ASSERT_EQ(ha.range, hb.range);
      ASSERT_EQ(ha.material, hb.material);
    }
  }
}

TEST(Changes, EachRepavementAndMowingIsOnlyInItsStretchOfTheTestDrive) {
  for (const auto& f : catalog_files(kScenarios)) {
    const Scenario sc = load_scenario(f);
    if (sc.category == "repavement" || sc.category == "terrain") expect_change_only_in_stretch(sc.name);
  }
}

TEST(Changes, DotsToPaintReplacesBottsDotsWithPaint) {
  const Scenario sc = catalog("repavement_dots_to_paint_1");
  ASSERT_EQ(sc.road.markings, "botts_dots");
  const auto map = build(sc, DriveKind::Mapping), test = build(sc, DriveKind::Test);
  const double line = 0.5 * sc.road.median_width + (sc.road.lanes - 1) * sc.road.lane_width;  // lane 0 | lane 1
  const ChangeSpec& c = sc.changes[0];
  auto count = [&](const World& w, double s0, double s1, Material m) {
    int n = 0;
    for (double s = s0; s < s1; s += 0.02) {
      const Eigen::Vector2d q = xy(w, s, -line);
      n += w.surface_material(q.x(), q.y()) == m;
    }
    return n;
  };
  EXPECT_GT(count(*map, c.start_m + 0.1, c.end_m - 0.1, Material::BottsDot), 300);
  EXPECT_EQ(count(*test, c.start_m + 0.1, c.end_m - 0.1, Material::BottsDot), 0);
  EXPECT_EQ(count(*map, c.start_m, c.end_m, Material::PaintWhite), 0);
  // 3 m dashes every 12 m: a quarter of the stretch.
  const double painted = 0.02 * count(*test, c.start_m, c.end_m, Material::PaintWhite);
  EXPECT_NEAR(painted, 0.25 * (c.end_m - c.start_m), 10.0);
  EXPECT_GT(count(*test, c.end_m + 5.0, c.end_m + 60.0, Material::BottsDot), 20);
}

TEST(Changes, ShiftMarkingsMovesPaintByTheStatedOffset) {
  for (const char* name : {"repavement_shift_markings_1", "repavement_shift_markings_2", "repavement_shift_markings_3"}) {
    const Scenario sc = catalog(name);
    const ChangeSpec& c = sc.changes[0];
    const auto map = build(sc, DriveKind::Mapping), test = build(sc, DriveKind::Test);
    int paint = 0, same = 0, unshifted_same = 0;
    for (double s = c.start_m + 15.0; s < c.end_m - 15.0; s += 0.31) {
      for (double d = -25.0; d < 25.0; d += 0.037) {
        const Eigen::Vector2d q = xy(*map, s, d);
        const Material m = map->surface_material(q.x(), q.y());
        if (m != Material::PaintWhite && m != Material::PaintYellow) continue;
        ++paint;
        const Eigen::Vector2d t = xy(*test, s + c.longitudinal_shift_m, d + c.lateral_shift_m);
        same += test->surface_material(t.x(), t.y()) == m;
        unshifted_same += test->surface_material(q.x(), q.y()) == m;
      }
    }
    EXPECT_GT(paint, 1000) << name;
    EXPECT_GT(same, 0.98 * paint) << name;
    EXPECT_LT(unshifted_same, 0.5 * paint) << name;
  }
}

TEST(Changes, WidenRoadPavesBeyondTheOldShoulder) {
  const Scenario sc = catalog("repavement_widen_road_1");
  const ChangeSpec& c = sc.changes[0];
  const auto map = build(sc, DriveKind::Mapping), test = build(sc, DriveKind::Test);
  const double edge = 0.5 * sc.road.median_width + sc.road.lanes * sc.road.lane_width + sc.road.shoulder_width;
  const double mid = 0.5 * (c.start_m + c.end_m);
  const Eigen::Vector2d q = xy(*map, mid, -(edge + 0.5 * std::abs(c.lateral_shift_m)));
  const Material before = map->surface_material(q.x(), q.y()), after = test->surface_material(q.x(), q.y());
  EXPECT_TRUE(before == Material::Grass || before == Material::Gravel) << material_name(before);
  EXPECT_TRUE(after == Material::Concrete || after == Material::Asphalt) << material_name(after);
}

TEST(Changes, MowGrassLowersTheGrassTopByTheMowHeight) {
  for (const char* name : {"terrain_mow_1", "terrain_mow_3", "terrain_mow_4"}) {
    const Scenario sc = catalog(name);
    const ChangeSpec& c = sc.changes[0];
    const auto map = build(sc, DriveKind::Mapping), test = build(sc, DriveKind::Test);
    int grass = 0, lowered = 0, other_side_lowered = 0, other_side = 0;
    for (double s = c.start_m + 5.0; s < c.end_m - 5.0; s += 1.3) {
      for (double d = -70.0; d <= 70.0; d += 0.9) {
        const Eigen::Vector2d q = xy(*map, s, d);
        if (map->surface_material(q.x(), q.y()) != Material::Grass) continue;
        const double drop = map->surface_height(q.x(), q.y()) - test->surface_height(q.x(), q.y());
        const bool mown_side = c.side == "both" || (c.side == "left") == (d > 0.0);
        if (mown_side) {
          ++grass;
          lowered += std::abs(drop - c.mow_height_m) < 0.02;
        } else if (std::abs(d) > 1.0) {  // the raster blends the two sides at the median center
          ++other_side;
          other_side_lowered += std::abs(drop) > 1e-6;
        }
      }
    }
    EXPECT_GT(grass, 1000) << name;
    EXPECT_GT(lowered, 0.95 * grass) << name;
    EXPECT_EQ(other_side_lowered, 0) << name;
    if (c.side != "both") {
      EXPECT_GT(other_side, 1000) << name;
    }
  }
}

// A horizontal ray from the ego's LiDAR height toward one side, at the time the ego passes s.
bool side_ray_hits_traffic(const World& w, const Scenario& sc, double s, bool left) {
  const double speed = sc.speed_kph / 3.6;
  const RoadFrame f = w.path().frame_at(s, w.path().lane_center(0));
  const double yaw = f.heading + (left ? M_PI_2 : -M_PI_2);
  Hit hit;
  return w.raycast(f.position + Eigen::Vector3d(0, 0, 2.5), Eigen::Vector3d(std::cos(yaw), std::sin(yaw), 0.0), 1.5,
                   15.0, s / speed, hit) &&
         hit.is_traffic;
}

TEST(Changes, OccludersDriveBesideTheEgoOverTheirStretchOnTheirSide) {
  for (const auto& f : catalog_files(kScenarios)) {
    const Scenario sc = load_scenario(f);
    if (sc.category != "occlusion") continue;
    const auto map = build(sc, DriveKind::Mapping), test = build(sc, DriveKind::Test);
    for (const auto* w : {map.get(), test.get()}) {
      const ChangeSpec& c = w == test.get() ? sc.changes[0] : sc.mapping_changes[0];
      for (bool left : {false, true}) {
        const bool expected = c.side == "both" || (c.side == "left") == left;
        for (double s = c.start_m + 15.0; s < c.end_m - 15.0; s += 10.0) {
          ASSERT_EQ(side_ray_hits_traffic(*w, sc, s, left), expected) << sc.name << " s=" << s << " left=" << left;
        }
        for (double s : {c.start_m - 40.0, c.end_m + 40.0}) {
          ASSERT_FALSE(side_ray_hits_traffic(*w, sc, s, left)) << sc.name << " s=" << s;
        }
      }
      EXPECT_FALSE(w->traffic().empty());
    }
  }
}

}  // namespace
}  // namespace milepost::sim
