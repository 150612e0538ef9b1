#include "milepost/mapping/tile_cache.hpp"

#include "milepost/mapping/map_builder.hpp"
#include "milepost/mapping/tile_format.hpp"
#include "scratch_dir.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <random>
#include <string>
#include <thread>

namespace milepost::mapping {
namespace {

namespace fs = std::filesystem;

constexpr double kEast0 = 620032.0;    // on a tile border, so the strip starts a tile
constexpr double kNorth = 3460040.0;   // the road's centre line, inside one row of tiles
constexpr double kStripLength = 4000.0;

ManifestInfo strip_info() {
  ManifestInfo info;
  info.utm_zone = 51;
  info.build_time = "2024-05-01T06:00:00Z";
  info.source_drives = {"synthetic_strip"};
  return info;
}

// A straight 4 km road along east, 16 m wide, ~3000 points per 64 m tile.
const std::string& strip_map_dir() {
  static const ::milepost::test::ScratchDir scratch("milepost_tile_cache_strip");  // removed at exit
  static const std::string dir = [] {
    const std::string d = scratch.file("map");
    MapBuilder builder;
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const int points = static_cast<int>(kStripLength / 64.0 * 3000.0);
    for (int i = 0; i < points; ++i) {
      builder.add_point(kEast0 + kStripLength * u(rng), kNorth - 8.0 + 16.0 * u(rng),
                        12.0 + 0.3 * u(rng), static_cast<float>(255.0 * u(rng)));
    }
    write_map(d, builder.build(), strip_info());
    return d;
  }();
  return dir;
}

bool wait_until_loaded(const TileCache& cache, const TileIndex& index, double seconds) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (!cache.is_loaded(index)) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return true;
}

TEST(TileCache, LookupsBeforeLoadingReturnNullAndCountMisses) {
  TileCache cache(strip_map_dir());
  const TileIndex first = cache.grid().index_of(kEast0 + 1.0, kNorth);
  ASSERT_NE(cache.manifest().find(first), nullptr);
  EXPECT_EQ(cache.find(first), nullptr);  // nothing asked for yet
  EXPECT_EQ(cache.stats().misses, 1u);
  EXPECT_EQ(cache.find(TileIndex{0, 0}), nullptr);  // not in the map: not a miss
  EXPECT_EQ(cache.stats().misses, 1u);

  cache.update(kEast0 + 1.0, kNorth);
  ASSERT_TRUE(wait_until_loaded(cache, first, 5.0));
  const std::shared_ptr<const Tile> tile = cache.tile_at(kEast0 + 1.0, kNorth);
  ASSERT_NE(tile, nullptr);
  EXPECT_EQ(tile->info.index, first);
  EXPECT_EQ(cache.stats().misses, 1u);
}

TEST(TileCache, PrefetchKeepsUpWith120KmhAndEvictionBoundsTheCache) {
  TileCacheOptions options;
  options.radius_m = 150.0;
  options.max_tiles = 8;  // a strip has ~6 tiles within 150 m, so eviction runs all along
  TileCache cache(strip_map_dir(), options);

  const double speed = 33.3;  // m/s, 120 km/h
  const double dt = 0.1;      // s, 10 Hz
  const double time_scale = 20.0;  // simulated seconds per real second
  const double look_ahead = 50.0;  // m
  double x = kEast0 + 1.0;
  cache.update(x, kNorth);
  ASSERT_TRUE(wait_until_loaded(cache, cache.grid().index_of(x, kNorth), 5.0));
  ASSERT_TRUE(wait_until_loaded(cache, cache.grid().index_of(x + look_ahead, kNorth), 5.0));
  const uint64_t misses_at_start = cache.stats().misses;

  int steps = 0, blocked = 0;
  size_t max_resident = 0;
  const auto start = std::chrono::steady_clock::now();
  for (; x < kEast0 + kStripLength - 1.0; x += speed * dt, ++steps) {
    cache.update(x, kNorth);
    for (const double ahead : {0.0, look_ahead}) {
      const TileIndex index = cache.grid().index_of(x + ahead, kNorth);
      if (cache.manifest().find(index) != nullptr && cache.find(index) == nullptr) ++blocked;
    }
    max_resident = std::max(max_resident, cache.stats().resident);
    std::this_thread::sleep_until(start + std::chrono::duration<double>((steps + 1) * dt / time_scale));
  }
  const TileCacheStats s = cache.stats();
  std::printf("[ tile cache ] %d steps over %.0f m: %llu loads, %llu evictions, %llu misses, "
              "load time per tile mean %.2f ms max %.2f ms, at most %zu resident\n",
              steps, kStripLength, static_cast<unsigned long long>(s.loads),
              static_cast<unsigned long long>(s.evictions),
              static_cast<unsigned long long>(s.misses - misses_at_start),
              1e3 * s.load_seconds_mean(), 1e3 * s.load_seconds_max, max_resident);
  EXPECT_GT(steps, 1000);
  EXPECT_EQ(blocked, 0);
  EXPECT_EQ(s.misses, misses_at_start);
  EXPECT_EQ(s.load_failures, 0u);
  EXPECT_GE(s.loads, cache.manifest().tiles.size());
  EXPECT_GT(s.evictions, 0u);
  EXPECT_LE(max_resident, options.max_tiles);
}

TEST(TileCache, MissingTileIsAFailedLoadNotACrash) {
  const ::milepost::test::ScratchDir scratch("milepost_tile_cache_missing");
  const std::string dir = scratch.path().string();
  for (const auto& entry : fs::directory_iterator(strip_map_dir())) {
    fs::copy_file(entry.path(), fs::path(dir) / entry.path().filename());
  }
  TileCache cache(dir);
  const TileIndex first = cache.grid().index_of(kEast0 + 1.0, kNorth);
  const TileIndex second{first.x + 1, first.y};
  fs::remove(fs::path(dir) / tile_file_name(first));
  cache.update(kEast0 + 1.0, kNorth);
  ASSERT_TRUE(wait_until_loaded(cache, second, 5.0));
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (cache.stats().load_failures == 0 && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  EXPECT_EQ(cache.stats().load_failures, 1u);
  EXPECT_NE(cache.last_error().find(tile_file_name(first)), std::string::npos);
  EXPECT_EQ(cache.find(first), nullptr);
}

}  // namespace
}  // namespace milepost::mapping
