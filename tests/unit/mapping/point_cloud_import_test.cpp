// import_point_clouds: files with and without intensity in one map, the origin shift, progress.
#include "milepost/mapping/point_cloud_import.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "point_cloud_test_files.hpp"
#include "scratch_dir.hpp"

namespace milepost::mapping {
namespace {

namespace fs = std::filesystem;
using test::CloudPoint;
using test::FieldSpec;

class PointCloudImportTest : public ::testing::Test {
 protected:
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  ::milepost::test::ScratchDir scratch_{"milepost_point_cloud_import_test"};
  const fs::path dir_ = scratch_.path();
};

const std::vector<FieldSpec> kXyz = {{"x", 'F', 4, 1}, {"y", 'F', 4, 1}, {"z", 'F', 4, 1}};
const std::vector<FieldSpec> kXyzi = {{"x", 'F', 4, 1}, {"y", 'F', 4, 1}, {"z", 'F', 4, 1}, {"intensity", 'F', 4, 1}};

// A dense 8 m x 8 m patch at height z with one intensity.
std::vector<CloudPoint> patch(double x0, double z, float intensity) {
  std::vector<CloudPoint> pts;
  for (int i = 0; i < 64; ++i) {
    for (int j = 0; j < 64; ++j) {
      CloudPoint p;
      p.x = x0 + 0.0625 + 0.125 * i;
      p.y = 0.0625 + 0.125 * j;
      p.z = z + 0.015625 * ((i + j) % 4);
      p.intensity = intensity;
      pts.push_back(p);
    }
  }
  return pts;
}

TEST_F(PointCloudImportTest, CellsComeOnlyFromFilesThatCarryIntensity) {
  // The same area twice: once with intensity 100, once without (it must not pull the cells to 0);
  // a second area only without intensity gets voxels and no cells.
  test::write_pcd(path("with.pcd"), "binary", kXyzi, patch(0.0, 0.0, 100.0f));
  std::vector<CloudPoint> without = patch(0.0, 1.0, 0.0f);
  for (const auto& p : patch(16.0, 0.0, 0.0f)) without.push_back(p);
  test::write_ply(path("without.ply"), "ascii", kXyz, without);
  PointCloudImportConfig config;
  config.map.tile_size = 32.0;
  const PointCloudImportResult r = import_point_clouds({path("with.pcd"), path("without.ply")}, config);
  ASSERT_EQ(r.files.size(), 2u);
  EXPECT_TRUE(r.files[0].header.has_intensity);
  EXPECT_FALSE(r.files[1].header.has_intensity);
  EXPECT_TRUE(r.intensity_layer);
  EXPECT_EQ(r.points_added, 3u * 64u * 64u);
  ASSERT_EQ(r.tiles.size(), 1u);
  const Tile& t = r.tiles.front();
  EXPECT_EQ(t.cells.size(), 64u * 64u);  // the 8 m patch at 0.125 m; nothing from the second area
  for (const auto& c : t.cells) {
    EXPECT_EQ(c.mean(), 100.0);
    EXPECT_LT(c.index.x, 64);
  }
  // Voxels from every point: both heights over the first area and the second area.
  bool upper = false, second_area = false;
  for (const auto& v : t.voxels) {
    upper = upper || v.mean.z() > 0.9;
    second_area = second_area || v.mean.x() > 16.0;
  }
  EXPECT_TRUE(upper);
  EXPECT_TRUE(second_area);
}

TEST_F(PointCloudImportTest, WithoutAnyIntensityTheIntensityLayerIsEmpty) {
  test::write_pcd(path("xyz.pcd"), "binary_compressed", kXyz, patch(0.0, 0.0, 0.0f));
  PointCloudImportConfig config;
  const PointCloudImportResult r = import_point_clouds({path("xyz.pcd")}, config);
  EXPECT_FALSE(r.intensity_layer);
  ASSERT_EQ(r.tiles.size(), 1u);
  EXPECT_FALSE(r.tiles.front().voxels.empty());
  EXPECT_TRUE(r.tiles.front().cells.empty());
}

TEST_F(PointCloudImportTest, OriginIsAddedInDoubleAndProgressIsReported) {
  test::write_pcd(path("p.pcd"), "binary", kXyzi, patch(0.0, 0.0, 50.0f));
  PointCloudImportConfig config;
  config.origin = {640000.0, 5000000.0, 120.0};
  config.chunk_points = 1000;
  std::vector<PointCloudImportProgress> reports;
  const PointCloudImportResult r =
      import_point_clouds({path("p.pcd")}, config, 1500, [&](const PointCloudImportProgress& p) { reports.push_back(p); });
  ASSERT_EQ(r.tiles.size(), 1u);
  EXPECT_EQ(r.tiles.front().info.index, (TileIndex{10000, 78125}));
  for (const auto& v : r.tiles.front().voxels) EXPECT_GT(r.tiles.front().info.origin.z() + v.mean.z(), 119.9);
  // 4096 points in chunks of 1000, a report whenever 1500 more have arrived.
  ASSERT_EQ(reports.size(), 2u);
  EXPECT_EQ(reports[0].points_total, 2000u);
  EXPECT_EQ(reports[1].points_total, 4000u);
  EXPECT_EQ(reports[1].tiles, 1u);
  EXPECT_EQ(reports[1].file, 0u);
}

TEST_F(PointCloudImportTest, ABadFileIsReportedBeforeAnyPointIsRead) {
  test::write_pcd(path("good.pcd"), "binary", kXyzi, patch(0.0, 0.0, 50.0f));
  test::write_pcd(path("bad.pcd"), "binary", {{"x", 'F', 4, 1}, {"y", 'F', 4, 1}}, patch(0.0, 0.0, 50.0f));
  bool read_any = false;
  try {
    import_point_clouds({path("good.pcd"), path("bad.pcd")}, {}, 1, [&](const PointCloudImportProgress&) { read_any = true; });
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("bad.pcd: no 'z' field"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(read_any);
}

}  // namespace
}  // namespace milepost::mapping
