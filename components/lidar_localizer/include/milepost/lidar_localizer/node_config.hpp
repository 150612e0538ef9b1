#pragma once
// The configuration of milepost-lidar-localizer (one YAML file: the node's own keys and the
// localizer's section), shared with the offline runner so both read the same file the same way.
#include "milepost/common/config.hpp"
#include "milepost/lidar_localizer/localizer.hpp"
#include "milepost/lidar_localizer/prior_noise.hpp"

#include <cmath>
#include <string>

namespace milepost::lidar_localizer {

struct LidarLocalizerNodeConfig {
  std::string map_dir;
  std::string prior_source = "eskf";  // eskf | ground_truth
  PriorNoise ground_truth_noise;           // with prior_source ground_truth
  double prior_wait_s = 0.1;               // wait this long for the prior source to pass the scan time
  double max_prior_extrapolation_s = 0.15;
  double map_radius_m = 150.0;
  int map_max_tiles = 64;
  double startup_map_wait_s = 10.0;        // before the first scan only: let the tiles around it load
  // A prior this uncertain (the ESKF just started from GNSS) gets the wide search first.
  double wide_search_position_std_m = 0.5;
  double wide_search_yaw_std_deg = 0.5;
  LocalizerConfig localizer;

  // Whether a prior this uncertain gets the wide search first.
  bool wants_wide_search(const Prior& prior) const {
    return prior.position_std_m > wide_search_position_std_m || prior.yaw_std_rad > wide_search_yaw_std_deg * M_PI / 180.0;
  }

  static void describe(config::Schema<LidarLocalizerNodeConfig>& s) {
    using C = LidarLocalizerNodeConfig;
    s.field("map_dir", &C::map_dir, "map directory (milepost-map build or import)")
        .check([](const std::string& v) { return v.empty() ? std::string("is required") : std::string(); }, "a directory");
    s.field("prior_source", &C::prior_source, "where the prior comes from").one_of({"eskf", "ground_truth"});
    s.section("ground_truth_noise", &C::ground_truth_noise, "the noise on the truth that makes a ground_truth prior");
    s.field("prior_wait_s", &C::prior_wait_s, "longest wait for the prior to reach the scan time, s").range(0.0, 2.0);
    s.field("max_prior_extrapolation_s", &C::max_prior_extrapolation_s, "longest extrapolation of the prior, s").range(0.0, 2.0);
    s.field("map_radius_m", &C::map_radius_m, "tiles within this distance are kept loaded, m").range(50.0, 2000.0);
    s.field("map_max_tiles", &C::map_max_tiles, "resident tiles at most").range(9, 10000);
    s.field("startup_map_wait_s", &C::startup_map_wait_s, "wait for the first tiles before the first scan, s").range(0.0, 120.0);
    s.field("wide_search_position_std_m", &C::wide_search_position_std_m, "prior position std above which the wide search runs, m").range(0.01, 100.0);
    s.field("wide_search_yaw_std_deg", &C::wide_search_yaw_std_deg, "prior yaw std above which the wide search runs, deg").range(0.01, 180.0);
    s.section("localizer", &C::localizer, "the localizer (see milepost-localize --describe)");
  }
};

}  // namespace milepost::lidar_localizer
