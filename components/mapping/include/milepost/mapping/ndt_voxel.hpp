#pragma once
// NDT voxel statistics (DESIGN.md section 4, "LiDAR localizer": 0.8 m voxels, mean and covariance of
// the points in each). Coordinates are local to a tile origin held in double elsewhere, so the
// statistics here never see UTM-sized numbers.
#include <Eigen/Core>

#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>

namespace milepost::mapping {

struct NdtVoxelConfig {
  double voxel_size = 0.8;            // m, edge of a cubic voxel
  uint32_t min_points = 5;            // a voxel with fewer points is not part of the map
  // Eigenvalue clamping: every eigenvalue of the covariance is raised to at least
  // max(min_eigenvalue_ratio * largest eigenvalue, min_eigenvalue). The ratio keeps a planar or
  // linear voxel's Gaussian invertible with a bounded condition number (<= 1 / ratio); the absolute
  // floor covers voxels whose points (nearly) coincide, where the largest eigenvalue is ~0.
  double min_eigenvalue_ratio = 0.01;
  double min_eigenvalue = 1e-4;       // m^2 (1 cm standard deviation)
  // A voxel of a near-horizontal surface (the road: its points thin along a normal within
  // acos(0.9), 26 deg, of the vertical; or a horizontal line, one ring's arc) is stored as the surface, not
  // as its samples: the mean on the points' plane at the voxel's centre, in the plane the variance
  // of a spread over the whole voxel (edge^2 / 12), along the normal the points' own (clamped as
  // above). A map from one drive samples the far road only along its scans' ring circles, every
  // 3 m at highway speed; where in a voxel an arc lies would tell a scan where the mapping drive
  // took its scans, and the estimate would follow the two drives' phase along the road. The road
  // has no such structure; its height, crossfall and grade stay. Used when building a tile, not
  // stored in it.
  bool horizontal_surfaces = true;
  double horizontal_normal_min_z = 0.9;
};

// Integer voxel index relative to the tile origin: voxel (i, j, k) covers
// [i, i + 1) * voxel_size along x, and likewise for y, z.
struct VoxelIndex {
  int32_t x = 0;
  int32_t y = 0;
  int32_t z = 0;

  friend bool operator==(const VoxelIndex& a, const VoxelIndex& b) {
    return a.x == b.x && a.y == b.y && a.z == b.z;
  }
  friend bool operator!=(const VoxelIndex& a, const VoxelIndex& b) { return !(a == b); }
  // Lexicographic in (x, y, z): the order voxels are stored in a tile.
  friend bool operator<(const VoxelIndex& a, const VoxelIndex& b) {
    if (a.x != b.x) return a.x < b.x;
    if (a.y != b.y) return a.y < b.y;
    return a.z < b.z;
  }
};

struct VoxelIndexHash {
  size_t operator()(const VoxelIndex& v) const {
    // The usual spatial-hash primes (Teschner et al. 2003), as in KISS-ICP's VoxelHashMap.
    return static_cast<size_t>(static_cast<uint32_t>(v.x) * 73856093u ^
                               static_cast<uint32_t>(v.y) * 19349669u ^
                               static_cast<uint32_t>(v.z) * 83492791u);
  }
};

// The voxel holding a tile-local point.
VoxelIndex voxel_index_of(const Eigen::Vector3d& local, double voxel_size);

// Running count, mean and co-moment of the points of one voxel (Welford's algorithm, in double):
// no large sums are formed, so the result does not lose digits however many points arrive.
class NdtVoxelAccumulator {
 public:
  void add(const Eigen::Vector3d& local);

  uint32_t count() const { return count_; }
  const Eigen::Vector3d& mean() const { return mean_; }
  // Sample covariance (divided by n - 1, as PCL's VoxelGridCovariance); zero for n < 2.
  Eigen::Matrix3d covariance() const;

 private:
  uint32_t count_ = 0;
  Eigen::Vector3d mean_ = Eigen::Vector3d::Zero();
  Eigen::Matrix3d comoment_ = Eigen::Matrix3d::Zero();  // sum of (p - mean)(p - mean)^T
};

// The covariance with its eigenvalues clamped by the rule in NdtVoxelConfig.
Eigen::Matrix3d clamp_covariance(const Eigen::Matrix3d& covariance, double min_eigenvalue_ratio,
                                 double min_eigenvalue);

// One voxel of a tile's NDT layer, as stored.
struct NdtVoxel {
  VoxelIndex index;
  uint32_t count = 0;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();        // m, relative to the tile origin
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();  // m^2, clamped, symmetric
};

// A near-horizontal surface through a voxel's points (NdtVoxelConfig::horizontal_surfaces): its
// upward unit normal and the points' variance along it.
struct HorizontalSurface {
  Eigen::Vector3d normal;
  double normal_variance = 0.0;
};
// The surface of a voxel whose points have this covariance, or none (a wall, a pole, grass).
std::optional<HorizontalSurface> horizontal_surface(const Eigen::Matrix3d& covariance, double normal_min_z);

// The stored voxel for an accumulator, with the clamped covariance (a horizontal surface as the
// surface: NdtVoxelConfig::horizontal_surfaces).
NdtVoxel make_ndt_voxel(const VoxelIndex& index, const NdtVoxelAccumulator& acc,
                        const NdtVoxelConfig& config);

}  // namespace milepost::mapping
