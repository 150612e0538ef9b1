#include "milepost/lidar_localizer/scan_localizer.hpp"

#include "milepost/lidar_localizer/messages.hpp"

namespace milepost::lidar_localizer {

ScanLocalizer::ScanLocalizer(const LidarLocalizerNodeConfig& config, const mapping::TileGrid& grid, TileSource tiles)
    : config_(config), localizer_(config.localizer, grid, std::move(tiles)) {}

ScanOutcome ScanLocalizer::process(const msg::PointCloud& cloud, uint64_t dropped_scans, msg::LidarPose* out,
                                   const std::function<void(Prior&)>& prepare) {
  ScanOutcome o;
  const TimeNs stamp = from_msg_time(cloud.header().stamp());
  Prior prior;
  if (!history_.at(stamp, config_.max_prior_extrapolation_s, &prior)) {
    fill_unlocalized_lidar_pose(cloud.header(), msg::REASON_NO_PRIOR, localizer_.mode(), dropped_scans, out);
    return o;
  }
  o.has_prior = true;
  if (prepare) prepare(prior);
  RawScan scan = scan_from_msg(cloud);
  o.wide_search = config_.wants_wide_search(prior);
  const LocalizationResult r = localizer_.localize(std::move(scan), prior, static_cast<uint64_t>(stamp), o.wide_search);
  fill_lidar_pose(r, prior, cloud.header(), dropped_scans, out);
  o.status = r.status;
  o.total_ms = r.times.total_ms;
  return o;
}

}  // namespace milepost::lidar_localizer
