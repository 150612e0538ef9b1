#pragma once
// Scan preprocessing (the paper's Algorithm 1, before the optimization): deskew, crop, removal of
// the ego truck's own points, and the two samplers (NDT: 1 m voxel grid then a random 5000 points;
// intensity: 0.1 m 2D grid then a random 30000), seeded so a run is repeatable.
#include "milepost/lidar_localizer/pose_scoring.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <vector>

namespace milepost::lidar_localizer {

class WorkerPool;

// A scan as it arrives: body frame, each point with its time from the scan stamp (s, negative =
// measured earlier).
struct RawScan {
  BodyPoints points;
  std::vector<float> time_offset;
  bool deskewed = false;  // the driver already moved every point to the scan time
};

struct CropConfig {
  double min_range_m = 3.0;    // 3D distance from base_link
  double max_range_m = 60.0;
  double min_z_m = -5.0;       // body frame height window
  double max_z_m = 10.0;
  // The ego truck (cab and trailer), body frame; points inside are the truck's own.
  double ego_front_m = 2.5;
  double ego_rear_m = -16.0;
  double ego_half_width_m = 1.5;
  double ego_top_m = 4.5;

  template <typename S>
  static void describe(S& s) {
    using C = CropConfig;
    s.field("min_range_m", &C::min_range_m, "nearest point kept, m").range(0.0, 50.0);
    s.field("max_range_m", &C::max_range_m, "farthest point kept, m").range(1.0, 300.0);
    s.field("min_z_m", &C::min_z_m, "lowest point kept, body frame, m").range(-50.0, 0.0);
    s.field("max_z_m", &C::max_z_m, "highest point kept, body frame, m").range(0.0, 100.0);
    s.field("ego_front_m", &C::ego_front_m, "front of the ego truck, body x, m").range(0.0, 30.0);
    s.field("ego_rear_m", &C::ego_rear_m, "rear of the ego truck (trailer), body x, m").range(-40.0, 0.0);
    s.field("ego_half_width_m", &C::ego_half_width_m, "half width of the ego truck, m").range(0.0, 5.0);
    s.field("ego_top_m", &C::ego_top_m, "top of the ego truck, body z, m").range(0.0, 10.0);
  }
};

struct SamplerConfig {
  double ndt_voxel_m = 1.0;
  uint32_t ndt_points = 5000;
  double intensity_grid_m = 0.1;
  uint32_t intensity_points = 30000;
  // The intensity map describes the road surface band (milepost-map build's defaults): points
  // higher or farther away are not intensity candidates.
  double intensity_max_range_m = 12.0;  // horizontal, from base_link
  double intensity_max_z_m = 0.5;       // body frame
  uint64_t seed = 1;  // combined with the scan's own seed (its stamp), so each scan differs but repeats

  template <typename S>
  static void describe(S& s) {
    using C = SamplerConfig;
    s.field("ndt_voxel_m", &C::ndt_voxel_m, "voxel grid of the NDT sampler, m").range(0.05, 10.0);
    s.field("ndt_points", &C::ndt_points, "NDT points drawn from the voxel grid").range(10u, 100000u);
    s.field("intensity_grid_m", &C::intensity_grid_m, "2D grid of the intensity sampler, m").range(0.01, 5.0);
    s.field("intensity_points", &C::intensity_points, "intensity points drawn from the grid").range(10u, 300000u);
    s.field("intensity_max_range_m", &C::intensity_max_range_m, "intensity candidates within this horizontal range, m").range(1.0, 300.0);
    s.field("intensity_max_z_m", &C::intensity_max_z_m, "intensity candidates at most this high (body z), m").range(-5.0, 50.0);
    s.field("seed", &C::seed, "random seed of both samplers (combined with the scan stamp)");
  }
};

struct PreprocessStats {
  uint32_t input = 0;
  uint32_t non_finite = 0;
  uint32_t cropped = 0;
  uint32_t ego = 0;
  uint32_t kept = 0;
};

// Moves every point to the scan time with the body's motion during the sweep, constant over it:
// velocity v (body frame, m/s) and angular velocity w (body frame, rad/s). A point measured at
// time offset dt, when the body was at Exp(w dt), (v dt) relative to the scan-time pose, is at
// Exp(w dt) p + v dt in the scan-time body frame.
void deskew(const Eigen::Vector3d& velocity, const Eigen::Vector3d& angular_velocity, RawScan* scan);

// Drops non-finite points, points outside the crop window and the ego truck's points.
BodyPoints crop(const BodyPoints& points, const CropConfig& config, PreprocessStats* stats = nullptr);

// deskew, then crop, with `threads` >= 2 on two halves of the scan at once: the same points in
// the same order (a test compares them). The second half runs on `pool` (the localizer's), or
// without one on a thread of a pool made for the call.
BodyPoints deskew_and_crop(RawScan* scan, const Eigen::Vector3d& velocity, const Eigen::Vector3d& angular_velocity,
                           const CropConfig& config, PreprocessStats* stats, int threads, WorkerPool* pool = nullptr);

// SplitMix64 of a + 0x9E3779B97F4A7C15 (b + 1): numbers that differ in every bit for neighbouring
// inputs (the per-scan sampler seeds, the samplers' ranks).
uint64_t splitmix(uint64_t a, uint64_t b);

// The samplers keep, of each cell's points, the one of least rank: a seeded hash of the point's
// index, so each is as likely. (The first in firing order would sit where the sweep enters the
// cell, on the same side of every cell: on a spinning sensor's scan that biased the yaw.)
uint64_t sampler_rank(uint64_t seed, size_t index);

// How a sampler finds each point's cell. Auto: a dense array over the box of the points' cells when
// it spans at most 2^20 of them (a scan's crop window in 1 m voxels, its road band in 0.1 m cells),
// else a hash table. Both keep the same cells in the same order, so the sample is the same (a
// test compares them); Dense throws std::invalid_argument when the box is larger.
enum class CellIndex { Auto, Dense, Hashed };

// One point per occupied voxel (its point of least sampler_rank), then at most `count` of them drawn
// at random without replacement, returned in spatial order (1 m strips along x, then y).
// Deterministic in `seed`.
BodyPoints sample_voxel_grid(const BodyPoints& points, double voxel_m, uint32_t count, uint64_t seed,
                             CellIndex index = CellIndex::Auto);
// The points of the road surface band: horizontal range and height below the limits.
BodyPoints road_band(const BodyPoints& points, double max_range_m, double max_z_m);

// The same with 2D cells (x, y) for the intensity likelihood.
BodyPoints sample_grid_2d(const BodyPoints& points, double cell_m, uint32_t count, uint64_t seed,
                          CellIndex index = CellIndex::Auto);

}  // namespace milepost::lidar_localizer
