#include "milepost/lidar_localizer/localizer.hpp"

#include "synthetic_scene.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <map>

namespace milepost::lidar_localizer {
namespace {

const Eigen::Vector3d kUtm(512345.0, 3460123.0, 150.0);

struct Scene {
  std::vector<testing::ScenePoint> points;
  std::map<mapping::TileIndex, std::shared_ptr<const mapping::Tile>> tiles;
  explicit Scene(bool road_planes = true, double horizontal_jitter = 0.0)
      : points(testing::scene_points(kUtm, -120.0, 120.0, 0.1, 11, horizontal_jitter)) {
    for (auto& t : testing::build_tiles(points, 64.0, road_planes)) tiles[t.info.index] = std::make_shared<mapping::Tile>(std::move(t));
  }
  TileSource source() const {
    return [this](const mapping::TileIndex& i) -> std::shared_ptr<const mapping::Tile> {
      auto it = tiles.find(i);
      return it == tiles.end() ? nullptr : it->second;
    };
  }
};

const Scene& scene() {
  static const Scene s;
  return s;
}

RawScan raw_scan(const BodyPoints& p) {
  RawScan r;
  r.points = p;
  r.time_offset.assign(p.size(), 0.0f);
  return r;
}

LocalizerConfig light_config() {
  LocalizerConfig c;
  c.sampler.ndt_points = 2000;
  c.sampler.intensity_points = 8000;
  return c;
}

TEST(LidarLocalizer, RecoversThePoseFromAPriorOffBy30cmAnd03Degrees) {
  const Scene& s = scene();
  const Eigen::Vector3d truth = kUtm + Eigen::Vector3d(5.0, 1.8, 0.0 + 0.02 * 1.8 + 0.001 * 5.0);
  const double yaw = 0.0;
  const BodyPoints scan = testing::scan_at(s.points, truth, yaw, 60.0, 200000, 3);
  LidarLocalizer loc(light_config(), mapping::TileGrid(64.0), s.source());
  Prior prior;
  prior.position = truth + Eigen::Vector3d(0.25, -0.2, 0.15);
  prior.yaw = yaw + 0.3 * M_PI / 180.0;
  const LocalizationResult r = loc.localize(raw_scan(scan), prior, 1);
  const Eigen::Vector3d e = r.position - truth;
  EXPECT_LT(std::abs(e.y()), 0.05) << "lateral error";
  EXPECT_LT(std::abs(e.x()), 0.10) << "longitudinal error";
  EXPECT_LT(std::abs(e.z()), 0.05) << "height error";
  EXPECT_LT(std::abs(r.yaw - yaw) * 180.0 / M_PI, 0.1);
  EXPECT_EQ(r.status, msg::STATUS_OK) << reason_name(r.reason);
  EXPECT_GT(r.covariance(0, 0), 0.0);
  EXPECT_GT(r.covariance(5, 5), 0.0);
}

// The initial optimization fits z, roll and pitch to the points within optimization.max_range_m
// only. Here the points beyond 20 m are tilted by 0.29 deg about the body's x axis (as a sparse
// map's ring streaks mislead them): with all points roll follows the tilt (0.21 deg), within 15 m
// it stays at the truth.
TEST(LidarLocalizer, TheInitialOptimizationIgnoresPointsBeyondItsRange) {
  const Scene& s = scene();
  const Eigen::Vector3d truth = kUtm + Eigen::Vector3d(5.0, 1.8, 0.0 + 0.02 * 1.8 + 0.001 * 5.0);
  BodyPoints scan = testing::scan_at(s.points, truth, 0.0, 60.0, 200000, 3);
  for (size_t i = 0; i < scan.size(); ++i) {
    if (std::hypot(scan.x[i], scan.y[i]) > 20.0f) scan.z[i] += 0.005f * scan.y[i];
  }
  Prior prior;
  prior.position = truth;
  auto roll_deg = [&](double max_range_m) {
    LocalizerConfig c = light_config();
    c.optimization.max_range_m = max_range_m;
    LidarLocalizer loc(c, mapping::TileGrid(64.0), s.source());
    return loc.localize(raw_scan(scan), prior, 1).roll * 180.0 / M_PI;
  };
  const double all = roll_deg(1000.0), near = roll_deg(15.0);
  EXPECT_GT(std::abs(all), 0.1) << "the tilted far points should pull roll with them";
  EXPECT_LT(std::abs(near), 0.05) << "roll from the points within 15 m";
}

TEST(LidarLocalizer, AWideSearchRecoversFromAGnssGradePrior) {
  const Scene& s = scene();
  const Eigen::Vector3d truth = kUtm + Eigen::Vector3d(-30.0, -1.8, 0.02 * -1.8 + 0.001 * -30.0);
  const BodyPoints scan = testing::scan_at(s.points, truth, 0.0, 60.0, 200000, 8);
  LidarLocalizer loc(light_config(), mapping::TileGrid(64.0), s.source());
  Prior prior;
  prior.position = truth + Eigen::Vector3d(1.3, 0.9, 0.3);
  prior.yaw = 3.0 * M_PI / 180.0;
  const LocalizationResult narrow = loc.localize(raw_scan(scan), prior, 1, false);
  const LocalizationResult wide = loc.localize(raw_scan(scan), prior, 1, true);
  EXPECT_GT((narrow.position - truth).head<2>().norm(), 0.3) << "the normal grid cannot reach 1.6 m and 3 deg";
  EXPECT_LT((wide.position - truth).head<2>().norm(), 0.1);
  EXPECT_LT(std::abs(wide.yaw) * 180.0 / M_PI, 0.15);
  EXPECT_TRUE(wide.wide_search);
}

// A prior 0.7 m off laterally puts the truth beyond the grid's +-0.5 m: the posterior peaks on the
// grid's edge. The grid grown beyond it reaches the truth; without that (and without the pass
// re-centred on the peak) the estimate stays on the edge. The scene's road ends 12 m from its
// axis: a map of voxel samples keeps where in its voxels the road ends, the lateral structure that
// reaches 0.95 m here; road planes (the default) spread those edge voxels over the whole voxel.
TEST(LidarLocalizer, APeakOnTheGridsEdgeGrowsTheGrid) {
  static const Scene samples(false);
  const Scene& s = samples;
  const Eigen::Vector3d truth = kUtm + Eigen::Vector3d(12.0, 1.8, 0.02 * 1.8 + 0.001 * 12.0);
  const BodyPoints scan = testing::scan_at(s.points, truth, 0.0, 60.0, 200000, 5);
  Prior prior;
  prior.position = truth + Eigen::Vector3d(0.1, -0.7, 0.0);
  prior.yaw = 0.1 * M_PI / 180.0;
  LocalizerConfig grow = light_config();
  grow.search.max_recentres = 0;
  LocalizerConfig once = grow;
  once.edge_extensions = 0;
  LidarLocalizer plain(once, mapping::TileGrid(64.0), s.source());
  const LocalizationResult edge = plain.localize(raw_scan(scan), prior, 1);
  EXPECT_EQ(edge.extensions, 0);
  EXPECT_GT(std::abs((edge.position - truth).y()), 0.15) << "the grid reaches 0.5 m of the 0.7 m";

  // The re-centred pass alone reaches it too.
  LocalizerConfig recentre = once;
  recentre.search.max_recentres = 1;
  LidarLocalizer recentring(recentre, mapping::TileGrid(64.0), s.source());
  const LocalizationResult again = recentring.localize(raw_scan(scan), prior, 1);
  EXPECT_EQ(again.recentres, 1);
  EXPECT_LT(std::abs((again.position - truth).y()), 0.05) << "lateral error";

  // By quarters, at most twice (the defaults): 0.7 m off needs one (the edge at 0.76 m), 0.95 m
  // off two (1.03 m).
  LidarLocalizer loc(grow, mapping::TileGrid(64.0), s.source());
  const LocalizationResult r = loc.localize(raw_scan(scan), prior, 1);
  EXPECT_EQ(r.extensions, 1);
  EXPECT_EQ(r.grid->n_lat(), 25) << "a quarter of the 20 lateral hypotheses added";
  EXPECT_EQ(r.grid->n_lon(), 20);
  EXPECT_LT(std::abs((r.position - truth).y()), 0.05) << "lateral error";
  EXPECT_LT(std::abs((r.position - truth).x()), 0.10) << "longitudinal error";
  EXPECT_NE(r.status, msg::STATUS_LOST) << reason_name(r.reason);
  Prior far = prior;
  far.position = truth + Eigen::Vector3d(0.1, -0.95, 0.0);
  const LocalizationResult twice = loc.localize(raw_scan(scan), far, 1);
  EXPECT_EQ(twice.extensions, 2);
  EXPECT_EQ(twice.grid->n_lat(), 30);
  EXPECT_LT(std::abs((twice.position - truth).y()), 0.05) << "lateral error";

  // By one half, once.
  LocalizerConfig half = grow;
  half.edge_extension_fraction = 0.5;
  half.edge_extensions = 1;
  LidarLocalizer by_half(half, mapping::TileGrid(64.0), s.source());
  const LocalizationResult once_h = by_half.localize(raw_scan(scan), prior, 1);
  EXPECT_EQ(once_h.extensions, 1);
  EXPECT_EQ(once_h.grid->n_lat(), 30) << "half the 20 lateral hypotheses added";
  EXPECT_LT(std::abs((once_h.position - truth).y()), 0.05) << "lateral error";

  // A prior inside the grid leaves it where it is.
  prior.position = truth + Eigen::Vector3d(0.1, -0.2, 0.0);
  EXPECT_EQ(loc.localize(raw_scan(scan), prior, 1).extensions, 0);
}

// Inside its window the answer is a function of the scan and the map: the same scan localized
// from priors up to 0.6 m along, 0.3 m across and 0.3 deg off lands on the same pose. The height,
// roll and pitch held for every hypothesis are optimized where the peak is, not at the prior.
// The scene's points are off its sampling lattice (synthetic_scene.hpp): on it the NDT cost has two
// minima 2.5 cm either side of the truth, and the refinement below the grid step lands on either.
TEST(LidarLocalizer, TheAnswerDoesNotDependOnThePriorInsideTheWindow) {
  static const Scene jittered(true, 0.05);
  const Scene& s = jittered;
  const Eigen::Vector3d truth = kUtm + Eigen::Vector3d(8.0, 1.8, 0.02 * 1.8 + 0.001 * 8.0);
  const BodyPoints scan = testing::scan_at(s.points, truth, 0.0, 60.0, 200000, 9);
  LidarLocalizer loc(light_config(), mapping::TileGrid(64.0), s.source());
  std::vector<LocalizationResult> results;
  for (double lon : {-0.6, 0.0, 0.6}) {
    for (double lat : {-0.3, 0.3}) {
      for (double yaw_deg : {-0.3, 0.3}) {
        Prior prior;
        prior.position = truth + Eigen::Vector3d(lon, lat, 0.1);
        prior.yaw = yaw_deg * M_PI / 180.0;
        results.push_back(loc.localize(raw_scan(scan), prior, 1));
      }
    }
  }
  double spread_m = 0.0, spread_deg = 0.0, error_m = 0.0, error_deg = 0.0;
  for (const LocalizationResult& r : results) {
    error_m = std::max(error_m, (r.position - truth).head<2>().norm());
    error_deg = std::max(error_deg, std::abs(r.yaw) * 180.0 / M_PI);
    for (const LocalizationResult& q : results) {
      spread_m = std::max(spread_m, (r.position - q.position).head<2>().norm());
      spread_deg = std::max(spread_deg, std::abs(r.yaw - q.yaw) * 180.0 / M_PI);
    }
  }
  std::printf("prior invariance: spread %.4f m %.4f deg, error %.4f m %.4f deg\n", spread_m, spread_deg, error_m, error_deg);
  EXPECT_LT(spread_m, 0.03);
  EXPECT_LT(spread_deg, 0.02);
  EXPECT_LT(error_m, 0.03);
}

// A prior whose along-road std reaches beyond the grid (a state that dead-reckoned over a
// stretch without structure) gets a coarse pass over a window that covers it: 2 m off with a
// 0.7 m std, the pose is re-acquired. A prior that says it is good gets the normal pass only.
TEST(LidarLocalizer, ThePriorsUncertaintyWidensTheSearchWindow) {
  const Scene& s = scene();
  const Eigen::Vector3d truth = kUtm + Eigen::Vector3d(-10.0, 1.8, 0.02 * 1.8 - 0.001 * 10.0);
  const BodyPoints scan = testing::scan_at(s.points, truth, 0.0, 60.0, 200000, 12);
  LidarLocalizer loc(light_config(), mapping::TileGrid(64.0), s.source());
  Prior prior;
  prior.position = truth + Eigen::Vector3d(2.0, 0.0, 0.0);
  prior.longitudinal_std_m = 0.7;
  prior.lateral_std_m = 0.05;
  const LocalizationResult r = loc.localize(raw_scan(scan), prior, 1);
  EXPECT_TRUE(r.coarse_pass);
  EXPECT_LT((r.position - truth).head<2>().norm(), 0.05);
  Prior sure = prior;
  sure.position = truth + Eigen::Vector3d(0.1, 0.0, 0.0);
  sure.longitudinal_std_m = 0.1;
  EXPECT_FALSE(loc.localize(raw_scan(scan), sure, 1).coarse_pass);
}

TEST(LidarLocalizer, OutsideTheMapIsLost) {
  const Scene& s = scene();
  const BodyPoints scan = testing::scan_at(s.points, kUtm, 0.0, 60.0, 50000, 4);
  LidarLocalizer loc(light_config(), mapping::TileGrid(64.0), s.source());
  Prior prior;
  prior.position = kUtm + Eigen::Vector3d(2000.0, 0.0, 0.0);
  const LocalizationResult r = loc.localize(raw_scan(scan), prior, 1);
  EXPECT_EQ(r.status, msg::STATUS_LOST);
  EXPECT_EQ(r.reason, Reason::OutOfMap);
}

TEST(LidarLocalizer, TooFewPointsIsLost) {
  const Scene& s = scene();
  const BodyPoints scan = testing::scan_at(s.points, kUtm, 0.0, 60.0, 100, 5);
  LidarLocalizer loc(light_config(), mapping::TileGrid(64.0), s.source());
  Prior prior;
  prior.position = kUtm;
  const LocalizationResult r = loc.localize(raw_scan(scan), prior, 1);
  EXPECT_EQ(r.status, msg::STATUS_LOST);
  EXPECT_EQ(r.reason, Reason::TooFewPoints);
}

TEST(LidarLocalizer, SameScanAndSeedGiveTheSamePose) {
  const Scene& s = scene();
  const BodyPoints scan = testing::scan_at(s.points, kUtm, 0.0, 60.0, 100000, 6);
  LidarLocalizer a(light_config(), mapping::TileGrid(64.0), s.source());
  LidarLocalizer b(light_config(), mapping::TileGrid(64.0), s.source());
  Prior prior;
  prior.position = kUtm + Eigen::Vector3d(0.1, 0.1, 0.0);
  const auto ra = a.localize(raw_scan(scan), prior, 42), rb = b.localize(raw_scan(scan), prior, 42);
  EXPECT_EQ(ra.position, rb.position);
  EXPECT_EQ(ra.yaw, rb.yaw);
  EXPECT_EQ(ra.covariance, rb.covariance);
}


// Entering a tile swaps in the window the prefetcher built ahead of the vehicle; the poses are
// those of a localizer that builds every window on the scan's path.
TEST(LidarLocalizer, PrefetchedWindowsGiveTheSamePosesAsWindowsBuiltOnEntry) {
  const Scene& s = scene();
  LocalizerConfig ahead = light_config(), on_entry = light_config();
  ahead.local_map.prefetch_lookahead_s = 2.0;
  on_entry.local_map.prefetch_lookahead_s = 0.0;
  LidarLocalizer a(ahead, mapping::TileGrid(64.0), s.source());
  LidarLocalizer b(on_entry, mapping::TileGrid(64.0), s.source());
  const mapping::TileGrid grid(64.0);
  int tiles_entered = 0;
  mapping::TileIndex last = grid.index_of(kUtm.x() - 45.0, kUtm.y());
  for (int k = 0; k < 20; ++k) {  // 33 m/s, a scan every 5 m: two tile borders
    const double x = -45.0 + 5.0 * k;
    const Eigen::Vector3d truth = kUtm + Eigen::Vector3d(x, 1.8, 0.02 * 1.8 + 0.001 * x);
    const BodyPoints scan = testing::scan_at(s.points, truth, 0.0, 60.0, 60000, 20 + k);
    Prior prior;
    prior.position = truth + Eigen::Vector3d(0.2, -0.1, 0.1);
    prior.velocity_body = Eigen::Vector3d(33.0, 0.0, 0.0);
    const LocalizationResult ra = a.localize(raw_scan(scan), prior, k), rb = b.localize(raw_scan(scan), prior, k);
    EXPECT_EQ(ra.position, rb.position) << "scan " << k;
    EXPECT_EQ(ra.yaw, rb.yaw) << "scan " << k;
    const mapping::TileIndex here = grid.index_of(prior.position.x(), prior.position.y());
    if (k > 0 && here != last) {
      ++tiles_entered;
      EXPECT_NE(ra.window, LocalizationResult::Window::Built) << "scan " << k << " entered a tile";
      EXPECT_EQ(rb.window, LocalizationResult::Window::Built) << "scan " << k;
    } else if (k > 0) {
      EXPECT_EQ(ra.window, LocalizationResult::Window::Kept) << "scan " << k;
    }
    last = here;
  }
  EXPECT_EQ(tiles_entered, 2);
}

}  // namespace
}  // namespace milepost::lidar_localizer
