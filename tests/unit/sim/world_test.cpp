// The simulator's world: scenario catalog, road geometry, surfaces, raycasting, KITTI
// trajectories (the changes between the drives and the occluding traffic: world_changes_test.cpp).
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>

#include "milepost/sim/scenario.hpp"
#include "milepost/sim/world.hpp"
#include "scratch_dir.hpp"
#include "world_test_support.hpp"

namespace milepost::sim {
namespace {

using namespace testing;

// In one directory for the whole test program, removed when it exits.
std::string write_temp(const std::string& name, const std::string& text) {
  static const ::milepost::test::ScratchDir dir("milepost_world_test");
  const auto path = dir.file(name);
  std::ofstream(path) << text;
  return path;
}

TEST(Catalog, EveryFileLoadsWithTheCategoryCounts) {
  const auto files = catalog_files(kScenarios);
  ASSERT_EQ(files.size(), 48u);
  std::map<std::string, int> counts;
  for (const auto& f : files) {
    Scenario sc;
    ASSERT_NO_THROW(sc = load_scenario(f)) << f;
    counts[sc.category]++;
    EXPECT_EQ(sc.name.rfind(sc.category + "_", 0), 0u) << f;
    EXPECT_GE(sc.road.start_easting, 590000.0) << f;
    EXPECT_LE(sc.road.start_easting, 650000.0) << f;
    EXPECT_GE(sc.road.start_northing, 3430000.0) << f;
    EXPECT_LE(sc.road.start_northing, 3490000.0) << f;
    for (const auto& c : sc.changes) {  // a 1 km clip contains every change
      EXPECT_GE(c.start_m, 300.0) << f;
      EXPECT_LE(c.end_m, 900.0) << f;
    }
  }
  EXPECT_EQ(counts["urban"], 9);
  EXPECT_EQ(counts["highway"], 16);
  EXPECT_EQ(counts["repavement"], 9);
  EXPECT_EQ(counts["terrain"], 7);
  EXPECT_EQ(counts["occlusion"], 7);
}

TEST(Catalog, RepavementHasThreeOfEachKindAndOcclusionLastsTwoHundredMetres) {
  std::map<std::string, int> kinds;
  for (const auto& f : catalog_files(kScenarios)) {
    const Scenario sc = load_scenario(f);
    if (sc.category == "repavement") kinds[sc.changes.at(0).kind]++;
    if (sc.category == "terrain") {
      EXPECT_EQ(sc.changes.at(0).kind, "mow_grass");
    }
    if (sc.category == "occlusion") {
      ASSERT_EQ(sc.changes.size(), 1u);
      ASSERT_EQ(sc.mapping_changes.size(), 1u);
      EXPECT_GE(sc.changes[0].end_m - sc.changes[0].start_m, 200.0);
      EXPECT_NE(sc.changes[0].side, sc.mapping_changes[0].side);
      EXPECT_NE(sc.mapping_changes[0].side, "both");
    }
  }
  EXPECT_EQ(kinds["dots_to_paint"], 3);
  EXPECT_EQ(kinds["shift_markings"], 3);
  EXPECT_EQ(kinds["widen_road"], 3);
}

TEST(Scenario, UnknownKeyThrowsNamingFileAndKey) {
  const auto path = write_temp("highway_bad.yaml", "category: highway\nroad:\n  lanez: 2\n");
  try {
    load_scenario(path);
    FAIL() << "no error";
  } catch (const config::ConfigError& e) {
    EXPECT_EQ(e.file(), path);
    EXPECT_EQ(e.key(), "road.lanez");
    EXPECT_EQ(e.line(), 3);
  }
}

TEST(Scenario, OutOfRangeValuesThrowNamingTheKey) {
  const auto path = write_temp("terrain_bad.yaml",
                               "category: terrain\nchanges:\n  - kind: mow_grass\n    start_m: 300\n    end_m: 400\n"
                               "    mow_height_m: 7.0\n");
  try {
    load_scenario(path);
    FAIL() << "no error";
  } catch (const config::ConfigError& e) {
    EXPECT_EQ(e.file(), path);
    EXPECT_EQ(e.key(), "changes[0].mow_height_m");
  }
  const auto seg = write_temp("highway_seg.yaml", "category: highway\nroad:\n  segments: [\"spiral 100 30\"]\n");
  EXPECT_THROW(load_scenario(seg), config::ConfigError);
}

TEST(Scenario, CategoryMustMatchTheFileName) {
  const auto path = write_temp("urban_mismatch.yaml", "category: highway\n");
  try {
    load_scenario(path);
    FAIL() << "no error";
  } catch (const config::ConfigError& e) {
    EXPECT_EQ(e.key(), "category");
  }
}

TEST(Road, FrameIsContinuousAlongTheWholeClip) {
  const auto w = build(catalog("highway_4"), DriveKind::Test, 3400.0);
  const LanePath& p = w->path();
  EXPECT_DOUBLE_EQ(p.length(), 3400.0);
  RoadFrame prev = p.frame_at(0.0, p.lane_center(0));
  for (double s = 0.1; s <= 3400.0; s += 0.1) {
    const RoadFrame f = p.frame_at(s, p.lane_center(0));
    const double step = (f.position - prev.position).head<2>().norm();
    ASSERT_NEAR(step, 0.1, 0.005) << "s=" << s;
    ASSERT_LT(std::abs(f.position.z() - prev.position.z()), 0.01) << "s=" << s;
    ASSERT_LT(std::abs(std::remainder(f.heading - prev.heading, 2 * M_PI)), 1e-3) << "s=" << s;
    prev = f;
  }
}

TEST(Road, ArcHeadingChangesByLengthOverRadius) {
  Scenario sc = catalog("highway_1");
  sc.road.segments = {"line 200", "arc 600 1500", "line 200"};
  const auto w = build(sc, DriveKind::Test, 1000.0);
  const double h0 = w->path().frame_at(250.0, 0.0).heading, h1 = w->path().frame_at(750.0, 0.0).heading;
  EXPECT_NEAR(std::remainder(h1 - h0, 2 * M_PI), 500.0 / 1500.0, 1e-4);
  EXPECT_NEAR(w->path().frame_at(500.0, 0.0).curvature, 1.0 / 1500.0, 1e-9);
  // A straight keeps its heading; a right arc turns clockwise.
  sc.road.segments = {"line 200", "arc 600 -800", "line 200"};
  const auto r = build(sc, DriveKind::Test, 1000.0);
  EXPECT_NEAR(std::remainder(r->path().frame_at(750.0, 0.0).heading - r->path().frame_at(250.0, 0.0).heading, 2 * M_PI),
              -500.0 / 800.0, 1e-4);
  EXPECT_NEAR(std::remainder(r->path().frame_at(900.0, 0.0).heading - r->path().frame_at(850.0, 0.0).heading, 2 * M_PI),
              0.0, 1e-9);
}

TEST(Road, ProjectInvertsFrameAt) {
  const auto w = build(catalog("highway_4"), DriveKind::Test, 2000.0);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> S(0.0, 2000.0), D(-45.0, 45.0);
  for (int i = 0; i < 5000; ++i) {
    const double s = S(rng), d = D(rng);
    const Eigen::Vector3d p = w->path().frame_at(s, d).position;
    const RoadCoord rc = w->path().project(p.x(), p.y());
    ASSERT_NEAR(rc.s, s, 0.01) << s << " " << d;
    ASSERT_NEAR(rc.d, d, 0.01) << s << " " << d;
  }
}

TEST(Road, LanesAreRightOfTheMedianRightmostFirst) {
  const Scenario sc = catalog("highway_1");
  const auto w = build(sc, DriveKind::Test);
  const LanePath& p = w->path();
  EXPECT_EQ(p.lane_count(), sc.road.lanes);
  EXPECT_LT(p.lane_center(0), p.lane_center(1));
  EXPECT_NEAR(p.lane_center(1) - p.lane_center(0), sc.road.lane_width, 1e-12);
  EXPECT_LT(p.lane_center(p.lane_count() - 1), -0.5 * sc.road.median_width);
  // Lane centers are pavement, between the lines.
  for (int l = 0; l < p.lane_count(); ++l) {
    const Eigen::Vector2d q = xy(*w, 123.4, p.lane_center(l));
    EXPECT_EQ(w->surface_material(q.x(), q.y()), Material::Asphalt);
  }
}

TEST(World, PlacedAtUtmZone14Coordinates) {
  const auto w = build(catalog("highway_1"), DriveKind::Test);
  EXPECT_NEAR(w->origin().x(), 620000.0, 40000.0);
  EXPECT_NEAR(w->origin().y(), 3460000.0, 40000.0);
  EXPECT_NEAR(w->origin().z(), 180.0, 1e-9);
  EXPECT_NEAR((w->path().frame_at(0.0, 0.0).position - w->origin()).norm(), 0.0, 1e-6);
}

TEST(World, SameSeedSameRaycasts) {
  Scenario sc = catalog("highway_2");
  WorldOptions o;
  o.seed = 11;
  const auto a = World::build(sc, o), b = World::build(sc, o);
  o.seed = 12;
  const auto c = World::build(sc, o);
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  int differ_c = 0;
  for (int i = 0; i < 20000; ++i) {
    const double s = 500.0 + 400.0 * U(rng);
    const Eigen::Vector3d origin = a->path().frame_at(s, a->path().lane_center(0)).position + Eigen::Vector3d(0, 0, 3.5);
    const Eigen::Vector3d dir = Eigen::Vector3d(U(rng), U(rng), 0.3 * U(rng) - 0.1).normalized();
    Hit ha, hb, hc;
    const bool fa = a->raycast(origin, dir, 0.5, 120.0, s / 30.0, ha);
    const bool fb = b->raycast(origin, dir, 0.5, 120.0, s / 30.0, hb);
    ASSERT_EQ(fa, fb);
    if (fa) {
      ASSERT_EQ(ha.range, hb.range);
      ASSERT_EQ(ha.material, hb.material);
      ASSERT_EQ(ha.object_id, hb.object_id);
    }
    const bool fc = c->raycast(origin, dir, 0.5, 120.0, s / 30.0, hc);
    if (fa != fc || (fa && std::abs(ha.range - hc.range) > 1e-6)) ++differ_c;
  }
  EXPECT_GT(differ_c, 100);  // another seed is another world
}

TEST(World, RayStraightDownHitsTheSurfaceHeight) {
  const auto w = build(catalog("terrain_mow_2"), DriveKind::Test);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> S(0.0, 1000.0), D(-80.0, 80.0);
  int hits = 0;
  for (int i = 0; i < 5000; ++i) {
    const Eigen::Vector2d q = xy(*w, S(rng), D(rng));
    const double h = w->surface_height(q.x(), q.y());
    Hit hit;
    if (!w->raycast(Eigen::Vector3d(q.x(), q.y(), h + 30.0), -Eigen::Vector3d::UnitZ(), 0.1, 100.0, 0.0, hit)) {
      ADD_FAILURE() << "no hit at " << q.transpose();
      continue;
    }
    if (hit.object_id != 0) continue;  // a tree or sign above the ground
    ++hits;
    ASSERT_NEAR(hit.point.z(), h, 0.01);
    ASSERT_GT(hit.normal.z(), 0.5);
  }
  EXPECT_GT(hits, 4000);
}

TEST(World, RayAlongTheRoadAboveItHitsNothingNearby) {
  Scenario sc = catalog("highway_1");
  sc.roadside.overpass_spacing_m = sc.roadside.gantry_spacing_m = 0.0;
  const auto w = build(sc, DriveKind::Test);
  for (double s = 20.0; s < 950.0; s += 37.0) {
    const RoadFrame f = w->path().frame_at(s, w->path().lane_center(0));
    const Eigen::Vector3d dir(std::cos(f.heading), std::sin(f.heading), 0.0);
    Hit hit;
    EXPECT_FALSE(w->raycast(f.position + Eigen::Vector3d(0, 0, 1.5), dir, 0.0, 25.0, 0.0, hit)) << "s=" << s;
    // Slightly down, it meets the road ahead at about the right distance.
    const Eigen::Vector3d down = Eigen::Vector3d(dir.x(), dir.y(), -0.1).normalized();
    ASSERT_TRUE(w->raycast(f.position + Eigen::Vector3d(0, 0, 1.5), down, 0.0, 40.0, 0.0, hit)) << "s=" << s;
    EXPECT_NEAR(hit.range, 1.5 / (0.1 + f.grade) * std::sqrt(1.01), 1.5);
    const RoadCoord rc = w->path().project(hit.point.x(), hit.point.y());
    EXPECT_NEAR(rc.d, w->path().lane_center(0), 0.2);  // a straight ray drifts off a curve
    EXPECT_NEAR(hit.point.z(), w->path().frame_at(rc.s, rc.d).position.z(), 0.01);
    EXPECT_EQ(hit.object_id, 0u);
  }
}

TEST(World, MarchedGroundHitsMatchABruteForceMarch) {
  Scenario sc = catalog("terrain_mow_4");  // tall grass, ditches, hills: the hardest surface
  sc.roadside.tree_density = sc.roadside.building_density = 0.0;
  sc.roadside.sign_spacing_m = sc.roadside.mile_marker_spacing_m = sc.roadside.overpass_spacing_m = 0.0;
  sc.roadside.guardrails = false;
  sc.road.median = "grass";
  const auto w = build(sc, DriveKind::Test);
  std::mt19937_64 rng(21);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  int compared = 0;
  for (int i = 0; i < 400; ++i) {
    const double s = 500.0 + 300.0 * U(rng);
    const Eigen::Vector3d o = w->path().frame_at(s, w->path().lane_center(0) + 8.0 * U(rng)).position +
                              Eigen::Vector3d(0, 0, 2.0 + 1.5 * std::abs(U(rng)));
    const Eigen::Vector3d dir = Eigen::Vector3d(U(rng), U(rng), -0.02 - 0.3 * std::abs(U(rng))).normalized();
    double brute = -1.0;
    for (double r = 0.5; r <= 50.0; r += 0.005) {
      const Eigen::Vector3d p = o + r * dir;
      if (p.z() <= w->surface_height(p.x(), p.y())) {
        brute = r;
        break;
      }
    }
    Hit hit;
    const bool found = w->raycast(o, dir, 0.5, 50.0, 0.0, hit);
    ASSERT_EQ(found, brute > 0.0) << i;
    if (!found) continue;
    ++compared;
    ASSERT_NEAR(hit.range, brute, 0.01) << i;
  }
  EXPECT_GT(compared, 300);
}

// Homogeneous on purpose (DESIGN.md section 5): a typical highway has long stretches where
// nothing but the ground is seen beside the road.
TEST(World, TypicalHighwayHasStretchesWithoutRoadsideObjects) {
  Scenario sc = catalog("highway_1");
  const auto w = build(sc, DriveKind::Test, 3400.0);
  double run = 0.0, longest = 0.0;
  int object_hits = 0;
  for (double s = 0.0; s < 3400.0; s += 5.0) {
    const RoadFrame f = w->path().frame_at(s, w->path().lane_center(0));
    bool seen = false;
    for (double a = -2.6; a <= -0.5; a += 0.3) {  // the right roadside, ahead to behind
      const Eigen::Vector3d dir(std::cos(f.heading + a), std::sin(f.heading + a), 0.0);
      Hit hit;
      if (w->raycast(f.position + Eigen::Vector3d(0, 0, 2.5), dir, 0.5, 60.0, 0.0, hit) && hit.object_id != 0) {
        seen = true;
      }
    }
    object_hits += seen;
    run = seen ? 0.0 : run + 5.0;
    longest = std::max(longest, run);
  }
  EXPECT_GE(longest, 300.0);
  EXPECT_GT(object_hits, 0);  // but not empty: signs, trees
}

TEST(Materials, TableIsOrderedByReflectivity) {
  EXPECT_LT(material_properties(Material::Asphalt).reflectivity, material_properties(Material::Concrete).reflectivity);
  EXPECT_LT(material_properties(Material::Concrete).reflectivity, material_properties(Material::PaintWhite).reflectivity);
  EXPECT_TRUE(material_properties(Material::BottsDot).retroreflective);
  EXPECT_TRUE(material_properties(Material::SignFace).retroreflective);
  EXPECT_STREQ(material_name(Material::Grass), "grass");
  EXPECT_STREQ(material_name(Material::SignFace), "sign_face");
}

// Rays per second of a spinning 64-ring pattern from the ego on a typical highway, one core.
TEST(Benchmark, RaycastRate) {
  Scenario sc = catalog("highway_3");
  WorldOptions o;
  o.length_m = 1000.0;
  const auto t0 = std::chrono::steady_clock::now();
  const auto w = World::build(sc, o);
  const auto t1 = std::chrono::steady_clock::now();
  size_t rays = 0, hits = 0;
  for (double s = 100.0; s < 900.0; s += 100.0) {
    const RoadFrame f = w->path().frame_at(s, w->path().lane_center(0));
    const Eigen::Vector3d origin = f.position + Eigen::Vector3d(0, 0, 3.6);
    for (int ring = 0; ring < 64; ++ring) {
      const double el = (-25.0 + 40.0 * ring / 63.0) * M_PI / 180.0;
      for (int az = 0; az < 1024; ++az) {
        const double a = f.heading + 2.0 * M_PI * az / 1024.0;
        const Eigen::Vector3d dir(std::cos(el) * std::cos(a), std::cos(el) * std::sin(a), std::sin(el));
        Hit h;
        hits += w->raycast(origin, dir, 0.5, 120.0, s / 30.0, h);
        ++rays;
      }
    }
  }
  const auto t2 = std::chrono::steady_clock::now();
  const double build_s = std::chrono::duration<double>(t1 - t0).count();
  const double cast_s = std::chrono::duration<double>(t2 - t1).count();
  std::printf("world build (1 km): %.2f s; %zu rays, %.1f%% hits, %.2f Mrays/s\n", build_s, rays,
              100.0 * static_cast<double>(hits) / static_cast<double>(rays), static_cast<double>(rays) / cast_s / 1e6);
  EXPECT_GT(hits, rays / 3);
}

}  // namespace
}  // namespace milepost::sim

namespace milepost::sim {
namespace {

// A KITTI pose file of a 200 m straight then a 300 m left arc of radius 400 m (camera frame:
// z forward, x right), every 0.5 m.
std::vector<Eigen::Vector2d> write_kitti(const std::string& path) {
  std::ofstream out(path);
  std::vector<Eigen::Vector2d> ground;  // forward, left
  for (double s = 0.0; s <= 500.0; s += 0.5) {
    Eigen::Vector2d p;
    if (s <= 200.0) {
      p = {s, 0.0};
    } else {
      const double a = (s - 200.0) / 400.0;
      p = {200.0 + 400.0 * std::sin(a), 400.0 * (1.0 - std::cos(a))};
    }
    ground.push_back(p);
    // camera x = -left, y = 0 (flat), z = forward
    out << "1 0 0 " << -p.y() << " 0 1 0 0 0 0 1 " << p.x() << "\n";
  }
  return ground;
}

TEST(KittiTrajectory, RoadFollowsThePathOfAPoseFile) {
  const std::string file = ::testing::TempDir() + "route.kitti.txt";
  const auto ground = write_kitti(file);
  Scenario sc = catalog("highway_1");
  sc.road.trajectory_file = file;
  WorldOptions o;
  o.drive = DriveKind::Mapping;
  o.seed = 3;
  o.length_m = 480.0;
  const auto world = World::build(sc, o);
  const LanePath& path = world->path();
  EXPECT_NEAR(path.frame_at(100.0, 0.0).curvature, 0.0, 1e-4);
  EXPECT_NEAR(path.frame_at(350.0, 0.0).curvature, 1.0 / 400.0, 1e-4);
  // The reference line is the trajectory, rotated to the start heading and placed at the start.
  const double h0 = sc.road.start_heading_deg * M_PI / 180.0;
  const Eigen::Rotation2Dd rot(h0);
  const RoadFrame start = path.frame_at(0.0, 0.0);
  double worst = 0.0;
  for (double s = 0.0; s <= 480.0; s += 10.0) {
    const Eigen::Vector2d expected = start.position.head<2>() + rot * ground[static_cast<size_t>(s * 2)];
    worst = std::max(worst, (path.frame_at(s, 0.0).position.head<2>() - expected).norm());
  }
  EXPECT_LT(worst, 0.5) << "the road leaves the trajectory by " << worst << " m";
}

TEST(KittiTrajectory, BadPoseFilesAreClearErrors) {
  const std::string file = ::testing::TempDir() + "bad.kitti.txt";
  std::ofstream(file) << "1 0 0 0 0 1 0 0 0 0 1 0\n1 0 0 0 0 1\n";
  Scenario sc = catalog("highway_1");
  sc.road.trajectory_file = file;
  WorldOptions o;
  o.length_m = 100.0;
  try {
    World::build(sc, o);
    FAIL();
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find(file + ":2"), std::string::npos) << e.what();
  }
  sc.road.trajectory_file = "/nonexistent/route.txt";
  EXPECT_THROW(World::build(sc, o), std::runtime_error);
}

}  // namespace
}  // namespace milepost::sim
