#include "milepost/mapping/point_cloud_import.hpp"

#include <algorithm>

namespace milepost::mapping {

PointCloudImportResult import_point_clouds(const std::vector<std::string>& paths,
                                           const PointCloudImportConfig& config, uint64_t progress_every,
                                           const std::function<void(const PointCloudImportProgress&)>& progress) {
  PointCloudImportResult result;
  bool any_with = false;
  for (const auto& path : paths) {
    PointCloudFileImport f;
    f.path = path;
    f.header = read_point_cloud_header(path);
    any_with = any_with || f.header.has_intensity;
    result.files.push_back(f);
  }
  result.intensity_layer = any_with;

  // A point without intensity goes into the NDT layer only: it must not enter a cell as intensity 0.
  MapBuilder geometry(config.map);

  const Eigen::Vector3d& o = config.origin;
  uint64_t total = 0, next_report = progress_every;
  for (size_t i = 0; i < result.files.size(); ++i) {
    PointCloudFileImport& f = result.files[i];
    uint64_t file_points = 0;
    f.read = read_point_cloud(f.path, config.chunk_points, [&](const PointChunk& c) {
      for (size_t k = 0; k < c.size(); ++k) {
        const double x = o.x() + c.x[k], y = o.y() + c.y[k], z = o.z() + c.z[k];
        geometry.add_point(x, y, z, c.has_intensity ? c.intensity[k] : 0.0f, c.has_intensity);
      }
      file_points += c.size();
      total += c.size();
      if (progress && progress_every > 0 && total >= next_report) {
        next_report = total + progress_every;
        progress({i, file_points, total, geometry.tile_indices().size()});
      }
    });
  }
  result.points_added = geometry.points_added();

  std::vector<Tile> tiles = geometry.build();
  tiles.erase(std::remove_if(tiles.begin(), tiles.end(), [](const Tile& t) { return t.voxels.empty() && t.cells.empty(); }),
              tiles.end());
  result.tiles = std::move(tiles);
  return result;
}

}  // namespace milepost::mapping
