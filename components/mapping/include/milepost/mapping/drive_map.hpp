#pragma once
// Feeds a recorded drive into a MapBuilder: every LiDAR point is placed in the world with the
// truck's pose at the point's own measurement time (header.stamp + time_offset), interpolated from
// the drive's poses, which deskews the sweep (KISS-ICP's "Deskew", with the reference poses in
// place of a constant-velocity model).
#include "milepost/mapping/map_builder.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace milepost::mapping {

struct DriveMapOptions {
  double max_range_m = 60.0;   // points farther from the sensor origin (body frame, 3D) are skipped
  double max_height_m = 8.0;   // points higher than this above base_link (world up) are skipped
  int scan_stride = 1;         // use every n-th scan
  // The intensity layer describes the road-surface band only: a point enters it when it is within
  // intensity_max_range_m of base_link horizontally (body x, y) and no higher than
  // intensity_max_height_m in the body frame (base_link sits on the ground). Walls, poles,
  // vehicles and far sparse ground outside the band still go into the NDT layer. The LiDAR
  // localizer restricts its intensity points to the same band. 12 m holds the markings of the
  // ego's and the neighbouring lanes; the localizer is as accurate with it as with 40 m on the
  // simulated highway, and the map meets 10 MB/km.
  double intensity_max_range_m = 12.0;
  double intensity_max_height_m = 0.5;
};

struct DriveMapStats {
  uint64_t poses = 0;             // /ground_truth/pose messages read
  double distance_m = 0.0;        // path length of the poses (3D)
  uint64_t scans = 0;             // scans used (after the stride)
  uint64_t points_added = 0;      // points that entered the map's statistics (the NDT layer)
  uint64_t points_ndt_only = 0;   // of those, outside the intensity band (not in the intensity layer)
  uint64_t points_excluded = 0;   // points of voxels the multi-drive merge left out
  uint64_t points_out_of_range = 0;
  uint64_t points_too_high = 0;
  uint64_t points_outside_poses = 0;  // measured before the first or after the last pose
};

// Reads /ground_truth/pose and /sensors/lidar/points from the MCAP file at `mcap_path` and adds the
// deskewed points in world (UTM) coordinates. Throws std::runtime_error naming the file when it
// cannot be read, lacks either topic, has no messages on one or holds a message that does not decode;
// std::invalid_argument on options out of range.
void add_drive(MapBuilder& builder, const std::string& mcap_path, const DriveMapOptions& options,
               DriveMapStats* stats = nullptr);

struct MergedDrivesStats {
  uint32_t min_drives = 1;
  bool merged = false;             // two or more drives and min_drives >= 2: the merge ran
  MapBuilder::MergeStats merge;    // zero unless merged
  std::vector<DriveMapStats> drives;  // per drive, in the given order
};

// Several drives into one map. With two or more drives and min_drives >= 2 each drive is read
// twice: once to observe (MapBuilder::observe, drive numbers in the given order), then, after
// MapBuilder::exclude_unconfirmed(min_drives), to add the points; otherwise once, as add_drive.
// Throws as add_drive does, and std::invalid_argument on min_drives < 1 or more than 64 drives.
MergedDrivesStats add_drives(MapBuilder& builder, const std::vector<std::string>& mcap_paths,
                             const DriveMapOptions& options, uint32_t min_drives);

}  // namespace milepost::mapping
