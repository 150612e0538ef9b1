#pragma once
// The per-scan path of milepost-lidar-localizer and of the offline runner, one object for both:
// the prior at the scan's stamp from the history of the ESKF's (or the truth's) states, the
// wide-search decision, the localization and the LidarPose message. An offline run and the
// benchmark measure what the node runs.
#include <functional>

#include <milepost/msg/types.hpp>

#include "milepost/lidar_localizer/localizer.hpp"
#include "milepost/lidar_localizer/node_config.hpp"
#include "milepost/lidar_localizer/prior_history.hpp"

namespace milepost::lidar_localizer {

struct ScanOutcome {
  bool has_prior = false;  // false: answered LOST / NO_PRIOR
  bool wide_search = false;
  Status status = msg::STATUS_LOST;
  double total_ms = 0.0;  // the localization's wall time (0 without a prior)
};

class ScanLocalizer {
 public:
  ScanLocalizer(const LidarLocalizerNodeConfig& config, const mapping::TileGrid& grid, TileSource tiles);

  // Where the priors go, in stamp order (PriorHistory::add).
  PriorHistory& history() { return history_; }
  Mode mode() const { return localizer_.mode(); }

  // One scan into `out`. Without a prior within max_prior_extrapolation_s of the scan's stamp:
  // LOST / NO_PRIOR. Otherwise `prepare` sees the prior first (the node adds its ground-truth
  // noise and moves its map window there), then the scan is localized, with the wide search when
  // the prior is poor (LidarLocalizerNodeConfig::wants_wide_search). Throws std::exception on a
  // malformed cloud (scan_from_msg), with `out` untouched.
  ScanOutcome process(const msg::PointCloud& cloud, uint64_t dropped_scans, msg::LidarPose* out,
                      const std::function<void(Prior&)>& prepare = {});

 private:
  LidarLocalizerNodeConfig config_;
  LidarLocalizer localizer_;
  PriorHistory history_;
};

}  // namespace milepost::lidar_localizer
