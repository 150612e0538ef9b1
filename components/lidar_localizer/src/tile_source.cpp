#include "milepost/lidar_localizer/tile_source.hpp"

#include <list>
#include <map>
#include <mutex>

#include "milepost/mapping/manifest.hpp"

namespace milepost::lidar_localizer {

struct DirectoryTileSource::State {
  std::string dir;
  mapping::MapManifest manifest;
  std::mutex mutex;
  size_t keep = 32;
  std::list<mapping::TileIndex> order;  // most recent first
  std::map<mapping::TileIndex, std::shared_ptr<const mapping::Tile>> tiles;
};

DirectoryTileSource::DirectoryTileSource(const std::string& map_dir, size_t keep) : state_(std::make_shared<State>()) {
  state_->dir = map_dir;
  state_->manifest = mapping::read_manifest(map_dir);
  state_->keep = keep;
  grid_ = std::make_shared<mapping::TileGrid>(state_->manifest.tile_size);
}

std::shared_ptr<const mapping::Tile> DirectoryTileSource::operator()(const mapping::TileIndex& index) {
  {
    std::lock_guard<std::mutex> lock(state_->mutex);
    auto it = state_->tiles.find(index);
    if (it != state_->tiles.end()) return it->second;
  }
  const mapping::ManifestTile* entry = state_->manifest.find(index);
  if (!entry) return nullptr;
  // Read without the lock: the window prefetcher reads at idle priority while the scan's thread
  // looks up the tiles it already has.
  auto tile = std::make_shared<const mapping::Tile>(mapping::read_map_tile(state_->dir, state_->manifest, *entry));
  std::lock_guard<std::mutex> lock(state_->mutex);
  if (auto it = state_->tiles.find(index); it != state_->tiles.end()) return it->second;  // read twice at once
  state_->tiles[index] = tile;
  state_->order.push_front(index);
  while (state_->order.size() > state_->keep) {
    state_->tiles.erase(state_->order.back());
    state_->order.pop_back();
  }
  return tile;
}

}  // namespace milepost::lidar_localizer
