#pragma once
// The localizer's view of a map: the tiles around the vehicle, loaded ahead of time on a background
// thread. Lookups never wait for I/O: they return what is loaded, or nullptr (counted as a miss
// when the map has the tile but it is not loaded yet).
#include "milepost/mapping/manifest.hpp"
#include "milepost/mapping/tile.hpp"

#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <thread>

namespace milepost::mapping {

struct TileCacheOptions {
  double radius_m = 150.0;  // tiles whose square comes within this distance of the vehicle are loaded
  size_t max_tiles = 64;    // resident tiles at most; the farthest from the vehicle go first
};

struct TileCacheStats {
  uint64_t loads = 0;           // tiles read and decoded
  uint64_t load_failures = 0;   // tiles that could not be read (missing, corrupt); not retried
  uint64_t evictions = 0;
  uint64_t misses = 0;          // lookups of a map tile that was not loaded
  size_t resident = 0;          // tiles loaded now
  double load_seconds_total = 0.0;
  double load_seconds_max = 0.0;
  double load_seconds_mean() const { return loads > 0 ? load_seconds_total / loads : 0.0; }
};

class TileCache {
 public:
  // Reads the manifest (throws std::runtime_error as read_manifest does) and starts the loader.
  explicit TileCache(std::string map_dir, TileCacheOptions options = {});
  ~TileCache();  // stops and joins the loader
  TileCache(const TileCache&) = delete;
  TileCache& operator=(const TileCache&) = delete;

  // The vehicle position (UTM, m). Returns at once; the loader replans around the newest position,
  // nearest tiles first.
  void update(double x, double y);

  std::shared_ptr<const Tile> find(const TileIndex& index) const;
  std::shared_ptr<const Tile> tile_at(double x, double y) const;
  // Whether a tile is loaded; unlike find, never counts a miss.
  bool is_loaded(const TileIndex& index) const;

  TileCacheStats stats() const;
  // The message of the most recent load failure, empty if none.
  std::string last_error() const;
  const MapManifest& manifest() const { return manifest_; }
  const TileGrid& grid() const { return grid_; }

 private:
  struct Position {
    double x = 0.0;
    double y = 0.0;
  };
  void run();
  // Distance from (x, y) to the nearest point of a tile's square; 0 inside it.
  double distance_to(const TileIndex& index, const Position& p) const;
  std::vector<TileIndex> wanted_tiles(const Position& p) const;
  void evict_beyond_capacity(const Position& p);  // requires mutex_

  const std::string map_dir_;
  const TileCacheOptions options_;
  const MapManifest manifest_;
  const TileGrid grid_;

  mutable std::mutex mutex_;
  std::condition_variable wake_;
  bool stop_ = false;
  bool have_position_ = false;
  uint64_t position_generation_ = 0;
  Position position_;
  std::map<TileIndex, std::shared_ptr<const Tile>> loaded_;
  std::set<TileIndex> failed_;
  mutable TileCacheStats stats_;
  std::string last_error_;
  std::thread loader_;
};

}  // namespace milepost::mapping
