#include "milepost/mapping/manifest.hpp"

#include "milepost/mapping/map_builder.hpp"
#include "milepost/mapping/tile_format.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <unistd.h>

namespace milepost::mapping {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

std::vector<Tile> sample_tiles() {
  MapBuilder builder;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int i = 0; i < 30000; ++i) {
    // A 150 m stretch of road: three tiles along x.
    builder.add_point(620000.0 + 150.0 * u(rng), 3460010.0 + 8.0 * u(rng), 12.0 + 0.3 * u(rng),
                      static_cast<float>(255.0 * u(rng)));
  }
  return builder.build();
}

ManifestInfo sample_info() {
  ManifestInfo info;
  info.utm_zone = 51;
  info.hemisphere = Hemisphere::North;
  info.build_time = "2024-05-01T06:00:00Z";
  info.source_drives = {"drive_2024-04-30_a", "drive_2024-04-30_b"};
  return info;
}

std::string temp_dir(const std::string& name) {
  const std::string dir =
      ::testing::TempDir() + "milepost_manifest_" + std::to_string(::getpid()) + "_" + name;
  fs::remove_all(dir);
  return dir;
}

std::string read_text(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void write_text(const fs::path& path, const std::string& text) {
  std::ofstream(path, std::ios::trunc) << text;
}

std::string manifest_error(const std::string& dir) {
  try {
    read_manifest(dir);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "no error";
}

TEST(MapManifest, RoundTripsEveryField) {
  const std::vector<Tile> tiles = sample_tiles();
  ASSERT_EQ(tiles.size(), 3u);
  const std::string dir = temp_dir("round_trip");
  const MapManifest written = write_map(dir, tiles, sample_info());
  const MapManifest read = read_manifest(dir);

  EXPECT_EQ(read.format_version, kManifestFormatVersion);
  EXPECT_EQ(read.info.utm_zone, 51);
  EXPECT_EQ(read.info.hemisphere, Hemisphere::North);
  EXPECT_EQ(read.info.build_time, "2024-05-01T06:00:00Z");
  EXPECT_EQ(read.info.source_drives, sample_info().source_drives);
  EXPECT_EQ(read.tile_size, 64.0);
  EXPECT_EQ(read.ndt_voxel_size, 0.8);
  EXPECT_EQ(read.intensity_cell_size, 0.125);
  ASSERT_EQ(read.tiles.size(), tiles.size());
  for (size_t i = 0; i < tiles.size(); ++i) {
    const ManifestTile& e = read.tiles[i];
    EXPECT_EQ(e.index, tiles[i].info.index);
    EXPECT_EQ(e.file, tile_file_name(tiles[i].info.index));
    EXPECT_EQ(e.crc32, written.tiles[i].crc32);
    EXPECT_EQ(e.voxel_count, tiles[i].voxels.size());
    EXPECT_EQ(e.cell_count, tiles[i].cells.size());
    EXPECT_TRUE(fs::exists(fs::path(dir) / e.file));
    EXPECT_EQ(read_map_tile(dir, read, e).voxels.size(), tiles[i].voxels.size());
  }
  EXPECT_NE(read.find(tiles[1].info.index), nullptr);
  EXPECT_EQ(read.find(TileIndex{0, 0}), nullptr);
  EXPECT_TRUE(verify_map(dir).empty());
  fs::remove_all(dir);
}

TEST(MapManifest, SouthernHemisphereRoundTrips) {
  const std::string dir = temp_dir("south");
  ManifestInfo info = sample_info();
  info.hemisphere = Hemisphere::South;
  write_map(dir, sample_tiles(), info);
  EXPECT_EQ(read_manifest(dir).info.hemisphere, Hemisphere::South);
  fs::remove_all(dir);
}

TEST(MapManifest, IntensityBandRoundTripsAndIsOptional) {
  const std::string dir = temp_dir("band");
  ManifestInfo info = sample_info();
  write_map(dir, sample_tiles(), info);
  EXPECT_EQ(read_text(fs::path(dir) / kManifestFileName).find("intensity_band"), std::string::npos);
  EXPECT_FALSE(read_manifest(dir).info.intensity_band.has_value());

  info.intensity_band = IntensityBand{40.0, 0.5};
  write_map(dir, sample_tiles(), info);
  const MapManifest m = read_manifest(dir);
  ASSERT_TRUE(m.info.intensity_band.has_value());
  EXPECT_EQ(m.info.intensity_band->max_range_m, 40.0);
  EXPECT_EQ(m.info.intensity_band->max_height_m, 0.5);
  EXPECT_TRUE(verify_map(dir).empty());

  const fs::path path = fs::path(dir) / kManifestFileName;
  std::string text = read_text(path);
  const size_t at = text.find("max_range: 40");
  ASSERT_NE(at, std::string::npos) << text;
  text.replace(at, 13, "max_range: -1");
  write_text(path, text);
  EXPECT_THAT(manifest_error(dir), HasSubstr("'intensity_band.max_range'"));

  info.intensity_band = IntensityBand{0.0, 0.5};
  EXPECT_THROW(write_map(dir, sample_tiles(), info), std::invalid_argument);
  fs::remove_all(dir);
}

TEST(MapManifest, WriteRefusesInvalidInfo) {
  const std::string dir = temp_dir("invalid_info");
  ManifestInfo info = sample_info();
  info.utm_zone = 61;
  EXPECT_THROW(write_map(dir, sample_tiles(), info), std::invalid_argument);
  info = sample_info();
  info.build_time.clear();
  EXPECT_THROW(write_map(dir, sample_tiles(), info), std::invalid_argument);
  EXPECT_THROW(write_map(dir, {}, sample_info()), std::invalid_argument);
  fs::remove_all(dir);
}

TEST(MapManifest, CorruptedTileIsReportedByVerifyNamingTheFile) {
  const std::vector<Tile> tiles = sample_tiles();
  const std::string dir = temp_dir("corrupt");
  write_map(dir, tiles, sample_info());
  const std::string name = tile_file_name(tiles[1].info.index);
  {
    std::fstream f(fs::path(dir) / name, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(static_cast<std::streamoff>(kTileHeaderSize + 40));
    f.put('\x5a');
  }
  const std::vector<std::string> problems = verify_map(dir);
  ASSERT_EQ(problems.size(), 1u);
  EXPECT_THAT(problems[0], HasSubstr(name));
  EXPECT_THAT(problems[0], HasSubstr("CRC-32"));
  fs::remove_all(dir);
}

TEST(MapManifest, MissingTileFileIsAClearError) {
  const std::vector<Tile> tiles = sample_tiles();
  const std::string dir = temp_dir("missing_tile");
  write_map(dir, tiles, sample_info());
  const std::string name = tile_file_name(tiles[0].info.index);
  fs::remove(fs::path(dir) / name);
  const std::vector<std::string> problems = verify_map(dir);
  ASSERT_EQ(problems.size(), 1u);
  EXPECT_THAT(problems[0], HasSubstr(name));
  EXPECT_THAT(problems[0], HasSubstr("missing"));
  const MapManifest m = read_manifest(dir);
  try {
    read_map_tile(dir, m, m.tiles[0]);
    ADD_FAILURE() << "no error for a missing tile file";
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), HasSubstr(name));
  }
  fs::remove_all(dir);
}

TEST(MapManifest, MissingKeyIsAClearError) {
  const std::string dir = temp_dir("missing_key");
  write_map(dir, sample_tiles(), sample_info());
  const fs::path path = fs::path(dir) / kManifestFileName;
  const std::string text = read_text(path);

  std::string no_voxel_size = text;
  const size_t line = no_voxel_size.find("ndt_voxel_size:");
  ASSERT_NE(line, std::string::npos);
  no_voxel_size.erase(line, no_voxel_size.find('\n', line) - line + 1);
  write_text(path, no_voxel_size);
  std::string error = manifest_error(dir);
  EXPECT_THAT(error, HasSubstr("map.yaml"));
  EXPECT_THAT(error, HasSubstr("'ndt_voxel_size'"));
  EXPECT_THAT(error, HasSubstr("missing"));

  std::string no_crc = text;
  const size_t crc = no_crc.find("crc32:");
  ASSERT_NE(crc, std::string::npos);
  no_crc.erase(crc, no_crc.find(',', crc) - crc + 1);
  write_text(path, no_crc);
  error = manifest_error(dir);
  EXPECT_THAT(error, HasSubstr("map.yaml"));
  EXPECT_THAT(error, HasSubstr("'tiles[0].crc32'"));

  std::string bad_hemisphere = text;
  const size_t h = bad_hemisphere.find("hemisphere: N");
  ASSERT_NE(h, std::string::npos);
  bad_hemisphere.replace(h, 13, "hemisphere: Q");
  write_text(path, bad_hemisphere);
  EXPECT_THAT(manifest_error(dir), HasSubstr("'hemisphere'"));

  fs::remove(path);
  EXPECT_THAT(manifest_error(dir), HasSubstr("missing or unreadable"));
  ASSERT_EQ(verify_map(dir).size(), 1u);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace milepost::mapping
