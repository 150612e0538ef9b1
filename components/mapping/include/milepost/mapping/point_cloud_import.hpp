#pragma once
// Maps from point-cloud files (an Autoware pointcloud_map.pcd, a surveyed PLY): every point of
// every file is streamed into one MapBuilder, so the files never have to fit in memory together.
#include "milepost/mapping/map_builder.hpp"
#include "milepost/mapping/point_cloud_file.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace milepost::mapping {

struct PointCloudImportConfig {
  MapBuilderConfig map;
  // The files' coordinates are local to a frame whose origin is this UTM point (an Autoware map's
  // map frame); it is added in double. Zero: the files hold UTM coordinates.
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  size_t chunk_points = size_t{1} << 16;
};

struct PointCloudImportProgress {
  size_t file = 0;             // index into the file list
  uint64_t file_points = 0;    // points of this file read so far
  uint64_t points_total = 0;   // points of all files read so far
  size_t tiles = 0;            // tiles touched so far
};

struct PointCloudFileImport {
  std::string path;
  PointCloudHeader header;
  PointCloudReadStats read;
};

struct PointCloudImportResult {
  std::vector<PointCloudFileImport> files;
  uint64_t points_added = 0;
  // The NDT layer comes from every point; the intensity layer only from files that carry an
  // intensity, and is empty when none does.
  bool intensity_layer = false;
  std::vector<Tile> tiles;  // as MapBuilder::build
};

// Reads every header first (so a bad file is reported before hours of reading), then streams the
// points. `progress` is called about every `progress_every` points (0: never).
PointCloudImportResult import_point_clouds(
    const std::vector<std::string>& paths, const PointCloudImportConfig& config, uint64_t progress_every = 0,
    const std::function<void(const PointCloudImportProgress&)>& progress = {});

}  // namespace milepost::mapping
