#include "milepost/mapping/point_cloud_import.hpp"

#include <algorithm>
#include <memory>

namespace milepost::mapping {

PointCloudImportResult import_point_clouds(const std::vector<std::string>& paths,
                                           const PointCloudImportConfig& config, uint64_t progress_every,
                                           const std::function<void(const PointCloudImportProgress&)>& progress) {
  PointCloudImportResult result;
  bool any_with = false, any_without = false;
  for (const auto& path : paths) {
    PointCloudFileImport f;
    f.path = path;
    f.header = read_point_cloud_header(path);
    (f.header.has_intensity ? any_with : any_without) = true;
    result.files.push_back(f);
  }
  result.intensity_layer = any_with;

  MapBuilder geometry(config.map);
  // With files both with and without intensity, the cells come from a second builder fed only the
  // points that have one: a point without intensity must not enter a cell as intensity 0.
  std::unique_ptr<MapBuilder> texture;
  if (any_with && any_without) texture = std::make_unique<MapBuilder>(config.map);

  const Eigen::Vector3d& o = config.origin;
  uint64_t total = 0, next_report = progress_every;
  for (size_t i = 0; i < result.files.size(); ++i) {
    PointCloudFileImport& f = result.files[i];
    uint64_t file_points = 0;
    f.read = read_point_cloud(f.path, config.chunk_points, [&](const PointChunk& c) {
      for (size_t k = 0; k < c.size(); ++k) {
        const double x = o.x() + c.x[k], y = o.y() + c.y[k], z = o.z() + c.z[k];
        const float intensity = c.has_intensity ? c.intensity[k] : 0.0f;
        geometry.add_point(x, y, z, intensity);
        if (texture && c.has_intensity) texture->add_point(x, y, z, intensity);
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
  if (!any_with) {
    for (auto& t : tiles) t.cells.clear();
  } else if (texture) {
    const std::vector<Tile> textured = texture->build();
    // Both lists are in TileIndex order; take each tile's cells from the textured one.
    auto it = textured.begin();
    for (auto& t : tiles) {
      while (it != textured.end() && it->info.index < t.info.index) ++it;
      t.cells = it != textured.end() && it->info.index == t.info.index ? it->cells : std::vector<IntensityCell>{};
    }
  }
  // The lookup tables index the layers as built; the cells were replaced.
  if (!any_with || texture) {
    for (auto& t : tiles) t.build_index();
  }
  tiles.erase(std::remove_if(tiles.begin(), tiles.end(), [](const Tile& t) { return t.voxels.empty() && t.cells.empty(); }),
              tiles.end());
  result.tiles = std::move(tiles);
  return result;
}

}  // namespace milepost::mapping
