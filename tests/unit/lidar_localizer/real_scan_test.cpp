// The localizer on real data: two scans of a 32-beam Velodyne (HDL-32E) a few metres apart on a
// street, from fast_gicp's test data (BSD-3, see LICENSE.fast_gicp-BSD3.txt beside them). A map is
// imported from the first scan and the second is localized in it; relative.txt is the 4x4 pose of
// the second scan in the first one's frame. Skipped where the data is absent.
#include "milepost/lidar_localizer/localizer.hpp"
#include "milepost/lidar_localizer/messages.hpp"
#include "milepost/mapping/point_cloud_file.hpp"
#include "milepost/mapping/point_cloud_import.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <ostream>
#include <string>

namespace milepost::lidar_localizer {
namespace {

namespace fs = std::filesystem;

const std::string kDataDir = MILEPOST_SOURCE_DIR "/../shared/data/real/hdl32_scan_pair";
constexpr double kDeg = M_PI / 180.0;

Eigen::Matrix4d read_relative(const std::string& path) {
  std::ifstream in(path);
  Eigen::Matrix4d T;
  for (int i = 0; i < 16; ++i) {
    if (!(in >> T(i / 4, i % 4))) throw std::runtime_error(path + ": expected 16 numbers");
  }
  return T;
}

// The map of one scan, held in memory: a sensor-frame map, so "world" is the first scan's frame.
struct ScanMap {
  std::map<mapping::TileIndex, std::shared_ptr<const mapping::Tile>> tiles;
  explicit ScanMap(const std::string& pcd) {
    mapping::PointCloudImportConfig c;
    c.map.tile_size = 64.0;
    for (auto& t : mapping::import_point_clouds({pcd}, c).tiles) {
      tiles[t.info.index] = std::make_shared<mapping::Tile>(std::move(t));
    }
  }
  TileSource source() const {
    return [this](const mapping::TileIndex& i) -> std::shared_ptr<const mapping::Tile> {
      auto it = tiles.find(i);
      return it == tiles.end() ? nullptr : it->second;
    };
  }
};

RawScan read_scan(const std::string& pcd) {
  const mapping::PointCloudData d = mapping::read_point_cloud_file(pcd);
  RawScan scan;
  for (size_t i = 0; i < d.size(); ++i) {
    scan.points.push_back(static_cast<float>(d.x[i]), static_cast<float>(d.y[i]), static_cast<float>(d.z[i]),
                          d.has_intensity ? d.intensity[i] : 0.0f);
  }
  scan.deskewed = true;  // the file has no per-point times
  return scan;
}

// A small car with the sensor on its roof instead of the truck of the defaults: points from 1 m
// on, no ego box to speak of, and the whole height window (the scan's own frame is the sensor's).
LocalizerConfig car_config() {
  LocalizerConfig c;
  c.crop.min_range_m = 1.0;
  c.crop.ego_front_m = 0.1;
  c.crop.ego_rear_m = -0.1;
  c.crop.ego_half_width_m = 0.1;
  c.crop.ego_top_m = 0.1;
  c.crop.min_z_m = -20.0;
  c.crop.max_z_m = 30.0;
  // The map is one 32-beam scan: beyond about 15 m its rings are farther apart than a voxel, so a
  // voxel there holds a single ring's streak, whose thin vertical spread is the beam's, not a
  // surface's. Fitted to those streaks, the second scan's rings line up with the first's and roll
  // settles at the first scan's (0.34 deg off). The sampling still scores every point.
  c.optimization.max_range_m = 15.0;
  return c;
}

void print_marginals(const LocalizationResult& r) {
  const PoseGrid& g = *r.grid;
  auto row = [](const char* name, const std::vector<float>& pdf) {
    std::printf("  %-10s", name);
    for (float v : pdf) std::printf(" %5.3f", v);
    std::printf("\n");
  };
  std::printf("marginals over %d lon (step %.3f m), %d lat (step %.3f m), %d yaw (step %.4f deg) offsets\n", g.n_lon(),
              g.lon_step(), g.n_lat(), g.lat_step(), g.n_yaw(), g.yaw_step() / kDeg);
  for (const auto& [name, d] : {std::pair<const char*, const Distribution*>{"ndt", &r.posterior.ndt},
                                {"intensity", &r.posterior.intensity}, {"fused", &r.posterior.fused}}) {
    std::printf(" %s: mean lon %.3f m, lat %.3f m, yaw %.3f deg; flat %d, multi-modal %d\n", name, d->mean.x(),
                d->mean.y(), d->mean.z() / kDeg, d->flat, d->multi_modal);
    row("lon", d->lon_pdf);
    row("lat", d->lat_pdf);
    row("yaw", d->yaw_pdf);
  }
}

struct Perturbation {
  const char* name;
  double lon_m, lat_m, yaw_deg;
};

void PrintTo(const Perturbation& p, std::ostream* os) { *os << p.name; }

class RealHdl32ScanPair : public ::testing::TestWithParam<Perturbation> {};

TEST_P(RealHdl32ScanPair, LocalizesTheSecondScanInAMapOfTheFirstWithin5cmAnd05Degrees) {
  if (!fs::exists(kDataDir + "/251370668.pcd")) GTEST_SKIP() << kDataDir << " is absent";
  const ScanMap map(kDataDir + "/251370668.pcd");
  const Eigen::Matrix4d T = read_relative(kDataDir + "/relative.txt");
  const Eigen::Vector3d truth_p = T.block<3, 1>(0, 3);
  const Eigen::Matrix3d truth_R = T.block<3, 3>(0, 0);
  const Eigen::Vector3d rpy = roll_pitch_yaw(Eigen::Quaterniond(truth_R));

  const Perturbation& e = GetParam();
  Prior prior;
  const Eigen::Vector3d fwd = truth_R.col(0), left = truth_R.col(1);
  prior.position = truth_p + e.lon_m * Eigen::Vector3d(fwd.x(), fwd.y(), 0.0).normalized() +
                   e.lat_m * Eigen::Vector3d(left.x(), left.y(), 0.0).normalized();
  prior.roll = rpy.x();
  prior.pitch = rpy.y();
  prior.yaw = rpy.z() + e.yaw_deg * kDeg;

  LidarLocalizer loc(car_config(), mapping::TileGrid(64.0), map.source());
  const LocalizationResult r = loc.localize(read_scan(kDataDir + "/251371071.pcd"), prior, 1);

  const Eigen::Matrix3d R = quaternion_from_rpy(r.roll, r.pitch, r.yaw).toRotationMatrix();
  const Eigen::Vector3d err = truth_R.transpose() * (r.position - truth_p);
  const double angle_deg = Eigen::AngleAxisd(truth_R.transpose() * R).angle() / kDeg;
  const double yaw_deg = std::remainder(r.yaw - rpy.z(), 2.0 * M_PI) / kDeg;
  const double roll_deg = (r.roll - rpy.x()) / kDeg, pitch_deg = (r.pitch - rpy.y()) / kDeg;
  std::printf("prior off by lon %.2f m, lat %.2f m, yaw %.2f deg; status %s (%s); %u NDT + %u intensity points\n",
              e.lon_m, e.lat_m, e.yaw_deg, status_name(r.status), reason_name(r.reason), r.counts.ndt,
              r.counts.intensity);
  std::printf("error lon %.4f m, lat %.4f m, z %.4f m; roll %.4f, pitch %.4f, yaw %.4f deg (rotation %.4f deg)\n",
              err.x(), err.y(), err.z(), roll_deg, pitch_deg, yaw_deg, angle_deg);
  if (err.norm() > 0.05 || angle_deg > 0.2) print_marginals(r);

  EXPECT_LT(err.norm(), 0.05) << "position error (lon, lat, z) " << err.transpose();
  EXPECT_LT(std::abs(roll_deg), 0.2) << "roll error, deg (from the initial optimization)";
  EXPECT_LT(std::abs(pitch_deg), 0.2) << "pitch error, deg (from the initial optimization)";
  // Yaw: 0.5 deg, not 0.2. Every registration of this pair puts the yaw below relative.txt's: PCL's
  // GICP by 0.15-0.25 deg, its ICP by 0.13-0.30, its NDT by 0.05-0.11 (0.1-0.5 m voxel filters, a
  // start at relative.txt +-0.3 deg). Ours peak below it too, NDT's by 0.27-0.29 deg and the
  // intensity's by 0.12-0.16 (a fine grid, untempered). A map of one scan fits worse than the
  // nominal costs, so the posterior is tempered wide and its mean lands between that peak and the
  // prior. A change that breaks yaw still fails here.
  EXPECT_LT(std::abs(yaw_deg), 0.5) << "yaw error, deg";
  EXPECT_NE(r.status, msg::STATUS_LOST) << reason_name(r.reason);
}

INSTANTIATE_TEST_SUITE_P(PriorOff, RealHdl32ScanPair,
                         ::testing::Values(Perturbation{"AheadLeftCcw", 0.3, 0.0, 0.3},
                                           Perturbation{"RightCw", 0.0, -0.3, -0.3},
                                           Perturbation{"BehindRightCcw", -0.21, -0.21, 0.3}),
                         [](const ::testing::TestParamInfo<Perturbation>& i) { return std::string(i.param.name); });

// A scan localized in a map made from itself: the answer is the scan's own pose (the identity),
// whatever the prior inside the window. The pose sampling alone lands within 2.3 cm and 0.17 deg,
// on one of two points of a lon-yaw ridge that the prior picks (two to three of the grid's
// 0.05 deg yaw steps); the refinement below the grid step brings every prior's answer within
// 1.5 mm and 0.019 deg. The remaining yaw (all below zero, -0.004 to -0.019 deg) is the 1080-point
// NDT sample's: its points are not the ones whose means the map's voxels hold.
TEST(RealHdl32Scan, InAMapMadeFromItselfReturnsItsOwnPoseFromAnyPriorInTheWindow) {
  if (!fs::exists(kDataDir + "/251370668.pcd")) GTEST_SKIP() << kDataDir << " is absent";
  const std::string pcd = kDataDir + "/251370668.pcd";
  const ScanMap map(pcd);
  const RawScan scan = read_scan(pcd);
  LidarLocalizer loc(car_config(), mapping::TileGrid(64.0), map.source());
  double worst_m = 0.0, worst_deg = 0.0;
  for (double lon : {-0.6, 0.0, 0.6}) {
    for (double lat : {-0.3, 0.3}) {
      for (double yaw_deg : {-0.3, 0.3}) {
        Prior prior;
        prior.position = Eigen::Vector3d(lon, lat, 0.0);
        prior.yaw = yaw_deg * kDeg;
        const LocalizationResult r = loc.localize(scan, prior, 1);
        std::printf("prior %+.1f m %+.1f m %+.1f deg: error %+.4f %+.4f m, yaw %+.4f deg, %s; refined %d by %+.4f %+.4f m "
                    "%+.4f deg\n",
                    lon, lat, yaw_deg, r.position.x(), r.position.y(), r.yaw / kDeg, status_name(r.status), r.refined,
                    r.refinement.offset.x(), r.refinement.offset.y(), r.refinement.offset.z() / kDeg);
        EXPECT_TRUE(r.refined);
        worst_m = std::max(worst_m, r.position.head<2>().norm());
        worst_deg = std::max(worst_deg, std::abs(r.yaw) / kDeg);
      }
    }
  }
  std::printf("self map: worst %.4f m, %.4f deg\n", worst_m, worst_deg);
  EXPECT_LT(worst_m, 0.005);
  EXPECT_LT(worst_deg, 0.025);
}

}  // namespace
}  // namespace milepost::lidar_localizer

