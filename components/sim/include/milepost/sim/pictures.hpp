#pragma once
// What the sensors saw, for people: a bird's-eye PNG of a clip pair and PCD files of single scans.
#include <string>

#include "milepost/msg/types.hpp"
#include "milepost/sim/lidar.hpp"

namespace milepost::sim {

struct PictureOptions {
  double max_width_px = 6000;   // the along-road axis; the resolution follows from it
  double min_resolution_m = 0.2;
  int scan_stride = 1;          // use every n-th scan
  double max_point_range_m = 40.0;
  std::string output;           // the PNG; empty: CLIP_DIR/birdseye.png
};

// Renders CLIP_DIR/{mapping,test}.mcap (and scenario.yaml's changes) into CLIP_DIR/birdseye.png:
// for each drive an intensity strip and an elevation strip, road-aligned, with the trajectory and
// the changed stretches marked. Returns the PNG path.
std::string render_clip(const std::string& clip_dir, const PictureOptions& options = {});

// PCD v0.7, ASCII, fields x y z intensity ring.
void write_pcd(const msg::PointCloud& cloud, const std::string& path);
void write_pcd(const Scan& scan, const std::string& path);
// The k-th cloud (0-based) of /sensors/lidar/points in an MCAP file, written as PCD.
void export_pcd(const std::string& mcap_path, int scan_index, const std::string& pcd_path);

}  // namespace milepost::sim
