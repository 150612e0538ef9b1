#pragma once
// A TileSource (localizer.hpp) over a map directory.
#include <memory>
#include <string>

#include "milepost/mapping/tile.hpp"

namespace milepost::lidar_localizer {

// Reads tiles from a map directory on demand (synchronously) and keeps the recent ones: the tile
// source of the CLI and the offline runner, which must be deterministic.
class DirectoryTileSource {
 public:
  explicit DirectoryTileSource(const std::string& map_dir, size_t keep = 32);
  std::shared_ptr<const mapping::Tile> operator()(const mapping::TileIndex& index);
  const mapping::TileGrid& grid() const { return *grid_; }

 private:
  struct State;
  std::shared_ptr<State> state_;
  std::shared_ptr<mapping::TileGrid> grid_;
};

}  // namespace milepost::lidar_localizer
