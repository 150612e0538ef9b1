#pragma once
// A small synthetic highway for localizer tests: a ground plane with dashed lane markings, guard
// rails and poles, sampled into a map (MapBuilder tiles) and into body-frame scans at any pose.
#include "milepost/lidar_localizer/local_map.hpp"
#include "milepost/lidar_localizer/pose_scoring.hpp"
#include "milepost/mapping/map_builder.hpp"

#include <Eigen/Geometry>

#include <cmath>
#include <memory>
#include <random>
#include <vector>

namespace milepost::lidar_localizer::testing {

struct ScenePoint {
  Eigen::Vector3d p;
  float intensity;
};

// World points of the scene within [x0, x1] along the road (east), at UTM-like coordinates
// offset by `origin`. `spacing` is the sampling step on surfaces. The surfaces are sampled on a
// lattice that the 0.8 m voxels' faces share: a scan of the scene's own points then has them on
// those faces at the true pose, and the NDT cost below a lattice step is periodic with it (minima
// half a step either side of the truth). `horizontal_jitter` (m) moves each point by up to that
// much in x and y, as real surfaces are sampled.
inline std::vector<ScenePoint> scene_points(const Eigen::Vector3d& origin, double x0, double x1, double spacing,
                                            uint32_t seed, double horizontal_jitter = 0.0) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> jitter(0.0, 0.01);
  std::normal_distribution<float> inoise(0.0f, 3.0f);
  std::vector<ScenePoint> out;
  for (double x = x0; x <= x1; x += spacing) {
    for (double y = -12.0; y <= 12.0; y += spacing) {
      // Dashes 3 m long every 12 m on the lane lines at y = +-1.8 m, a solid edge line at y = +-5.4 m.
      const bool dash = std::abs(std::abs(y) - 1.8) < 0.075 && std::fmod(x + 1000.0, 12.0) < 3.0;
      const bool edge = std::abs(std::abs(y) - 5.4) < 0.1;
      const bool dots = std::abs(y) < 0.06 && std::fmod(x + 1000.0, 4.0) < 0.1;
      float i = 20.0f + 10.0f * static_cast<float>(std::sin(0.37 * x) * std::cos(0.21 * y));  // worn asphalt
      if (dash || edge) i = 180.0f;
      if (dots) i = 240.0f;
      const double z = 0.02 * y + 0.001 * x;  // crossfall and grade
      out.push_back({origin + Eigen::Vector3d(x, y, z + jitter(rng)), std::max(0.0f, i + inoise(rng))});
    }
    for (double side : {-8.0, 8.0}) {  // guard rails, 0.3 .. 0.8 m high, with a wave along the road
      for (double z = 0.3; z <= 0.8; z += spacing) {
        out.push_back({origin + Eigen::Vector3d(x, side + 0.1 * std::sin(0.05 * x), z + 0.02 * side + jitter(rng)), 60.0f});
      }
    }
  }
  for (double x = std::ceil(x0 / 17.0) * 17.0; x <= x1; x += 17.0) {  // poles, irregular in y
    const double y = 9.5 + 1.5 * std::sin(x);
    for (double z = 0.0; z <= 6.0; z += spacing) {
      for (double a = 0.0; a < 2.0 * M_PI; a += 0.6) {
        out.push_back({origin + Eigen::Vector3d(x + 0.1 * std::cos(a), y + 0.1 * std::sin(a), z), 90.0f});
      }
    }
  }
  if (horizontal_jitter > 0.0) {
    std::uniform_real_distribution<double> u(-horizontal_jitter, horizontal_jitter);
    for (auto& p : out) p.p += Eigen::Vector3d(u(rng), u(rng), 0.0);
  }
  return out;
}

// `road_planes`: road voxels as the road's plane (the default map); false: every voxel its samples.
inline std::vector<mapping::Tile> build_tiles(const std::vector<ScenePoint>& points, double tile_size = 64.0,
                                              bool road_planes = true) {
  mapping::MapBuilderConfig c;
  c.tile_size = tile_size;
  c.ndt.horizontal_surfaces = road_planes;
  mapping::MapBuilder builder(c);
  for (const auto& p : points) builder.add_point(p.p.x(), p.p.y(), p.p.z(), p.intensity);
  return builder.build();
}

// The window of tiles around world (x, y).
inline LocalMap local_map_at(const std::vector<mapping::Tile>& tiles, double x, double y, double z,
                             double tile_size = 64.0) {
  const mapping::TileGrid grid(tile_size);
  std::vector<std::shared_ptr<const mapping::Tile>> ptrs;
  for (const auto& t : tiles) ptrs.push_back(std::make_shared<mapping::Tile>(t));
  return LocalMap(ptrs, grid, grid.index_of(x, y), z);
}

// Scene points within `range` of a body pose (x, y, z, yaw; roll = pitch = 0), in the body frame.
inline BodyPoints scan_at(const std::vector<ScenePoint>& scene, const Eigen::Vector3d& position, double yaw,
                          double range, size_t max_points, uint32_t seed) {
  const Eigen::Matrix3d R = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  std::vector<size_t> idx;
  for (size_t i = 0; i < scene.size(); ++i) {
    if ((scene[i].p - position).head<2>().norm() < range) idx.push_back(i);
  }
  std::mt19937 rng(seed);
  std::shuffle(idx.begin(), idx.end(), rng);
  if (idx.size() > max_points) idx.resize(max_points);
  BodyPoints out;
  for (size_t i : idx) {
    const Eigen::Vector3d b = R.transpose() * (scene[i].p - position);
    out.push_back(static_cast<float>(b.x()), static_cast<float>(b.y()), static_cast<float>(b.z()), scene[i].intensity);
  }
  return out;
}

}  // namespace milepost::lidar_localizer::testing
