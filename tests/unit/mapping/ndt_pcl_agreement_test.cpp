// Our NDT voxels against PCL's pcl::VoxelGridCovariance (the voxel statistics Autoware's
// ndt_scan_matcher is built on) on a real HDL-32 scan, imported through `milepost-map import`.
//
// The grids coincide: PCL indexes voxel floor(p / leaf) from 0; our tiles are 64 m = 80 voxels of
// 0.8 m with origin_z = 0, so tile (i, j) voxel (a, b, c) is PCL voxel (80 i + a, 80 j + b, c).
// The eigenvalue rules differ in one documented way (NdtVoxelConfig): PCL raises eigenvalues to
// 0.01 x the largest only; ours also to an absolute floor of 1e-4 m^2, and keeps the voxels PCL
// rejects because their largest eigenvalue is ~0 (all points coincide). The comparison applies the
// same floor to PCL's covariance, and a second test builds without the floor to meet PCL's rule alone.
// Through the tile files the means and covariances carry float32 storage precision (tile_format.hpp:
// ~3e-8 m, 2^-24 relative), well inside the tolerances.
#include <gtest/gtest.h>
#include <pcl/filters/voxel_grid_covariance.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>

#include <Eigen/Eigenvalues>
#include <array>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "milepost/mapping/manifest.hpp"
#include "milepost/mapping/map_builder.hpp"
#include "milepost/mapping/point_cloud_file.hpp"
#include "scratch_dir.hpp"
#include "tool_run.hpp"

namespace milepost::mapping {
namespace {

namespace fs = std::filesystem;

constexpr double kLeaf = 0.8;
constexpr uint32_t kMinPoints = 5;  // ours by default; PCL's default is 6, set to the same
constexpr double kRatio = 0.01;     // PCL's min_covar_eigvalue_mult default and our ratio

std::string scan_path() {
  const char* dir = std::getenv("MILEPOST_REAL_DATA_DIR");
  return std::string(dir ? dir : "/work/shared/data/real") + "/hdl32_scan_pair/251370668.pcd";
}

struct PclVoxel {
  int nr_points = 0;  // -1: rejected by PCL (degenerate covariance)
  Eigen::Vector3d mean;
  Eigen::Matrix3d cov;
};

// PCL's leaves keyed by their global integer index.
std::map<std::array<int, 3>, PclVoxel> pcl_voxels(const PointCloudData& d, int min_points) {
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  for (size_t k = 0; k < d.size(); ++k) {
    cloud->push_back(pcl::PointXYZ(static_cast<float>(d.x[k]), static_cast<float>(d.y[k]), static_cast<float>(d.z[k])));
  }
  cloud->is_dense = true;  // the reader already dropped non-finite points
  pcl::VoxelGridCovariance<pcl::PointXYZ> grid;
  grid.setLeafSize(static_cast<float>(kLeaf), static_cast<float>(kLeaf), static_cast<float>(kLeaf));
  grid.setMinPointPerVoxel(min_points);
  grid.setCovEigValueInflationRatio(kRatio);
  grid.setInputCloud(cloud);
  pcl::PointCloud<pcl::PointXYZ> centroids;
  grid.filter(centroids, false);
  const Eigen::Vector3i min_b = grid.getMinBoxCoordinates();
  const Eigen::Vector3i mul = grid.getDivisionMultiplier();
  std::map<std::array<int, 3>, PclVoxel> out;
  for (const auto& [idx, leaf] : grid.getLeaves()) {
    if (leaf.nr_points >= 0 && leaf.nr_points < min_points) continue;
    // Invert idx = (ijk - min_b) . (1, dx, dx * dy).
    const int linear = static_cast<int>(idx);
    const std::array<int, 3> ijk = {linear % mul(1) + min_b(0), (linear / mul(1)) % (mul(2) / mul(1)) + min_b(1),
                                    linear / mul(2) + min_b(2)};
    out[ijk] = {leaf.nr_points, leaf.mean_, leaf.cov_};
  }
  return out;
}

struct OurVoxel {
  uint32_t count = 0;
  Eigen::Vector3d mean;  // world
  Eigen::Matrix3d cov;
};

std::map<std::array<int, 3>, OurVoxel> our_voxels(const std::vector<Tile>& tiles) {
  std::map<std::array<int, 3>, OurVoxel> out;
  for (const auto& t : tiles) {
    const int per_tile = static_cast<int>(std::lround(t.info.tile_size / t.info.ndt.voxel_size));
    for (const auto& v : t.voxels) {
      const std::array<int, 3> ijk = {t.info.index.x * per_tile + v.index.x, t.info.index.y * per_tile + v.index.y,
                                      v.index.z};
      out[ijk] = {v.count, t.info.origin + v.mean, v.covariance};
    }
  }
  return out;
}

Eigen::Matrix3d with_floor(const Eigen::Matrix3d& c, double floor) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> s(c);
  const Eigen::Vector3d ev = s.eigenvalues().cwiseMax(floor);
  return s.eigenvectors() * ev.asDiagonal() * s.eigenvectors().transpose();
}

// Counts of the comparison, for the failure messages.
struct Agreement {
  size_t compared = 0, pcl_rejected = 0;
  double max_mean_error = 0.0, max_cov_error = 0.0;
};

Agreement compare(const std::map<std::array<int, 3>, OurVoxel>& ours,
                  const std::map<std::array<int, 3>, PclVoxel>& pcl, double floor) {
  Agreement a;
  EXPECT_EQ(ours.size(), pcl.size()) << "voxel sets differ in size";
  for (const auto& [ijk, p] : pcl) {
    const auto it = ours.find(ijk);
    if (it == ours.end()) {
      ADD_FAILURE() << "PCL voxel (" << ijk[0] << ", " << ijk[1] << ", " << ijk[2] << ") missing from ours";
      continue;
    }
    const OurVoxel& o = it->second;
    if (p.nr_points < 0) {
      ++a.pcl_rejected;
      continue;
    }
    ++a.compared;
    EXPECT_EQ(o.count, static_cast<uint32_t>(p.nr_points));
    a.max_mean_error = std::max(a.max_mean_error, (o.mean - p.mean).cwiseAbs().maxCoeff());
    const Eigen::Matrix3d expected = floor > 0.0 ? with_floor(p.cov, floor) : p.cov;
    a.max_cov_error = std::max(a.max_cov_error, (o.cov - expected).cwiseAbs().maxCoeff() / std::max(expected.norm(), 1e-12));
  }
  return a;
}

class NdtPclAgreementTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!fs::exists(scan_path())) GTEST_SKIP() << scan_path() << " is not present";
    scan_ = read_point_cloud_file(scan_path());
  }
  ::milepost::test::ScratchDir scratch_{"milepost_ndt_pcl_test"};
  const fs::path dir_ = scratch_.path();
  PointCloudData scan_;
};

TEST_F(NdtPclAgreementTest, ImportedScanVoxelsMatchPclWithTheAbsoluteFloorApplied) {
  ASSERT_GT(scan_.size(), 60000u);
  const test_tools::ToolRun run =
      test_tools::run_tool("milepost-map", "import " + test_tools::quoted(scan_path()) + " --voxel-samples --out " + test_tools::quoted(dir_ / "map"));
  ASSERT_EQ(run.code, 0) << run.out;
  std::cout << run.out;
  const MapManifest m = read_manifest((dir_ / "map").string());
  ASSERT_DOUBLE_EQ(m.tile_size, 64.0);
  std::vector<Tile> tiles;
  for (const auto& e : m.tiles) tiles.push_back(read_map_tile((dir_ / "map").string(), m, e));
  ASSERT_GT(tiles.size(), 1u);  // the scan spans several tiles around the sensor
  const NdtVoxelConfig ndt = tiles.front().info.ndt;
  ASSERT_EQ(ndt.min_points, kMinPoints);
  ASSERT_DOUBLE_EQ(ndt.min_eigenvalue_ratio, kRatio);

  const Agreement a = compare(our_voxels(tiles), pcl_voxels(scan_, static_cast<int>(kMinPoints)), ndt.min_eigenvalue);
  EXPECT_GT(a.compared, 900u);
  EXPECT_LT(a.max_mean_error, 1e-5);
  EXPECT_LT(a.max_cov_error, 1e-6);
  std::cout << "compared " << a.compared << " voxels (" << a.pcl_rejected << " rejected by PCL, kept by us): max mean error "
            << a.max_mean_error << " m, max relative covariance error " << a.max_cov_error << "\n";
}

TEST_F(NdtPclAgreementTest, WithoutTheAbsoluteFloorOurRuleIsPcls) {
  MapBuilderConfig config;
  config.ndt.horizontal_surfaces = false;  // the points' statistics, as PCL keeps them
  config.ndt.min_eigenvalue = 0.0;
  config.ndt.min_points = 6;  // PCL's default count this time
  MapBuilder builder(config);
  for (size_t k = 0; k < scan_.size(); ++k) builder.add_point(scan_.x[k], scan_.y[k], scan_.z[k], scan_.intensity[k]);
  const Agreement a = compare(our_voxels(builder.build()), pcl_voxels(scan_, 6), 0.0);
  // In memory (no float32 storage) the two agree to double rounding.
  EXPECT_GT(a.compared, 800u);
  EXPECT_LT(a.max_mean_error, 1e-9);
  EXPECT_LT(a.max_cov_error, 1e-9);
  std::cout << "compared " << a.compared << " voxels (" << a.pcl_rejected << " rejected by PCL, kept by us): max mean error "
            << a.max_mean_error << " m, max relative covariance error " << a.max_cov_error << "\n";
}

TEST_F(NdtPclAgreementTest, ReaderAgreesWithPclsOwnBinaryCompressedWriter) {
  pcl::PointCloud<pcl::PointXYZI> cloud;
  for (size_t k = 0; k < scan_.size(); ++k) {
    pcl::PointXYZI p;
    p.x = static_cast<float>(scan_.x[k]);
    p.y = static_cast<float>(scan_.y[k]);
    p.z = static_cast<float>(scan_.z[k]);
    p.intensity = scan_.intensity[k];
    cloud.push_back(p);
  }
  const std::string path = (dir_ / "scan_compressed.pcd").string();
  ASSERT_EQ(pcl::io::savePCDFileBinaryCompressed(path, cloud), 0);
  const PointCloudData d = read_point_cloud_file(path);
  EXPECT_EQ(read_point_cloud_header(path).encoding, "binary_compressed");
  ASSERT_EQ(d.size(), scan_.size());
  ASSERT_TRUE(d.has_intensity);
  EXPECT_EQ(d.x, scan_.x);
  EXPECT_EQ(d.y, scan_.y);
  EXPECT_EQ(d.z, scan_.z);
  EXPECT_EQ(d.intensity, scan_.intensity);
}

}  // namespace
}  // namespace milepost::mapping
