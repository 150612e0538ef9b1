#include "milepost/mapping/tile_cache.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <utility>

namespace milepost::mapping {

TileCache::TileCache(std::string map_dir, TileCacheOptions options)
    : map_dir_(std::move(map_dir)),
      options_(options),
      manifest_(read_manifest(map_dir_)),
      grid_(manifest_.tile_size) {
  if (!(options_.radius_m >= 0.0) || options_.max_tiles == 0) {
    throw std::invalid_argument("TileCache: radius must be >= 0 and max_tiles > 0");
  }
  loader_ = std::thread([this] { run(); });
}

TileCache::~TileCache() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  loader_.join();
}

void TileCache::update(double x, double y) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    position_ = {x, y};
    have_position_ = true;
    ++position_generation_;
  }
  wake_.notify_all();
}

std::shared_ptr<const Tile> TileCache::find(const TileIndex& index) const {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto it = loaded_.find(index);
  if (it != loaded_.end()) return it->second;
  if (manifest_.find(index) != nullptr) ++stats_.misses;
  return nullptr;
}

std::shared_ptr<const Tile> TileCache::tile_at(double x, double y) const {
  return find(grid_.index_of(x, y));
}

bool TileCache::is_loaded(const TileIndex& index) const {
  std::lock_guard<std::mutex> lock(mutex_);
  return loaded_.count(index) > 0;
}

TileCacheStats TileCache::stats() const {
  std::lock_guard<std::mutex> lock(mutex_);
  TileCacheStats s = stats_;
  s.resident = loaded_.size();
  return s;
}

std::string TileCache::last_error() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return last_error_;
}

double TileCache::distance_to(const TileIndex& index, const Position& p) const {
  const double size = grid_.tile_size();
  const double x0 = index.x * size, y0 = index.y * size;
  const double dx = std::max({x0 - p.x, 0.0, p.x - (x0 + size)});
  const double dy = std::max({y0 - p.y, 0.0, p.y - (y0 + size)});
  return std::hypot(dx, dy);
}

std::vector<TileIndex> TileCache::wanted_tiles(const Position& p) const {
  // Scan only the index box around the vehicle, so planning costs the same on a 400 km map.
  const TileIndex lo = grid_.index_of(p.x - options_.radius_m, p.y - options_.radius_m);
  const TileIndex hi = grid_.index_of(p.x + options_.radius_m, p.y + options_.radius_m);
  std::vector<std::pair<double, TileIndex>> near;
  for (int32_t y = lo.y; y <= hi.y; ++y) {
    for (int32_t x = lo.x; x <= hi.x; ++x) {
      const TileIndex index{x, y};
      const double d = distance_to(index, p);
      if (d <= options_.radius_m && manifest_.find(index) != nullptr) near.emplace_back(d, index);
    }
  }
  std::sort(near.begin(), near.end(), [](const auto& a, const auto& b) {
    return a.first != b.first ? a.first < b.first : a.second < b.second;
  });
  if (near.size() > options_.max_tiles) near.resize(options_.max_tiles);
  std::vector<TileIndex> wanted;
  wanted.reserve(near.size());
  for (const auto& n : near) wanted.push_back(n.second);
  return wanted;
}

void TileCache::evict_beyond_capacity(const Position& p) {
  while (loaded_.size() > options_.max_tiles) {
    auto farthest = loaded_.begin();
    double farthest_d = -1.0;
    for (auto it = loaded_.begin(); it != loaded_.end(); ++it) {
      const double d = distance_to(it->first, p);
      if (d > farthest_d) {
        farthest_d = d;
        farthest = it;
      }
    }
    loaded_.erase(farthest);
    ++stats_.evictions;
  }
}

void TileCache::run() {
  std::unique_lock<std::mutex> lock(mutex_);
  uint64_t planned_generation = 0;
  while (true) {
    wake_.wait(lock, [&] { return stop_ || (have_position_ && position_generation_ != planned_generation); });
    if (stop_) return;
    planned_generation = position_generation_;
    const Position p = position_;
    lock.unlock();
    const std::vector<TileIndex> wanted = wanted_tiles(p);
    lock.lock();
    for (const TileIndex& index : wanted) {
      if (stop_) return;
      // A newer position replans, so the nearest tiles of where the vehicle is now come first.
      if (position_generation_ != planned_generation) break;
      if (loaded_.count(index) > 0 || failed_.count(index) > 0) continue;
      const ManifestTile& entry = *manifest_.find(index);
      lock.unlock();
      const auto start = std::chrono::steady_clock::now();
      std::shared_ptr<const Tile> tile;
      std::string error;
      try {
        tile = std::make_shared<const Tile>(read_map_tile(map_dir_, manifest_, entry));
      } catch (const std::exception& e) {
        error = e.what();
      }
      const double seconds =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      lock.lock();
      if (tile) {
        loaded_.emplace(index, std::move(tile));
        ++stats_.loads;
        stats_.load_seconds_total += seconds;
        stats_.load_seconds_max = std::max(stats_.load_seconds_max, seconds);
        evict_beyond_capacity(position_);
      } else {
        failed_.insert(index);
        ++stats_.load_failures;
        last_error_ = error;
      }
    }
  }
}

}  // namespace milepost::mapping
