#include "milepost/mapping/tile_format.hpp"

#include "milepost/mapping/map_builder.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <random>
#include <stdexcept>
#include <string>
#include <unistd.h>

namespace milepost::mapping {
namespace {

using ::testing::HasSubstr;

Tile sample_tile() {
  MapBuilder builder;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double e0 = 620000.0, n0 = 3460000.0;
  for (int i = 0; i < 20000; ++i) {
    // A road surface with some kerb height, inside one 64 m tile.
    builder.add_point(e0 + 8.0 + 16.0 * u(rng), n0 + 4.0 + 8.0 * u(rng), 12.0 + 0.3 * u(rng),
                      static_cast<float>(255.0 * u(rng)));
  }
  const std::vector<Tile> tiles = builder.build();
  EXPECT_EQ(tiles.size(), 1u);
  return tiles.front();
}

std::string temp_path(const std::string& name) {
  return ::testing::TempDir() + "milepost_mapping_" + std::to_string(::getpid()) + "_" + name;
}

void write_bytes(const std::string& path, const std::vector<uint8_t>& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
}

void expect_equal(const Tile& a, const Tile& b) {
  EXPECT_EQ(a.info.index, b.info.index);
  EXPECT_EQ(a.info.origin, b.info.origin);
  EXPECT_EQ(a.info.tile_size, b.info.tile_size);
  EXPECT_EQ(a.info.ndt.voxel_size, b.info.ndt.voxel_size);
  EXPECT_EQ(a.info.ndt.min_points, b.info.ndt.min_points);
  EXPECT_EQ(a.info.ndt.min_eigenvalue_ratio, b.info.ndt.min_eigenvalue_ratio);
  EXPECT_EQ(a.info.ndt.min_eigenvalue, b.info.ndt.min_eigenvalue);
  EXPECT_EQ(a.info.intensity.cell_size, b.info.intensity.cell_size);
  EXPECT_EQ(a.info.intensity.min_points, b.info.intensity.min_points);
  ASSERT_EQ(a.voxels.size(), b.voxels.size());
  for (size_t i = 0; i < a.voxels.size(); ++i) {
    EXPECT_EQ(a.voxels[i].index, b.voxels[i].index);
    EXPECT_EQ(a.voxels[i].count, b.voxels[i].count);
    EXPECT_EQ(a.voxels[i].mean, b.voxels[i].mean);
    EXPECT_EQ(a.voxels[i].covariance, b.voxels[i].covariance);
  }
  EXPECT_EQ(a.cells, b.cells);
}

std::string error_of(const std::string& path) {
  try {
    read_tile(path);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "no error";
}

TEST(TileFormat, RoundTripThroughAFileIsExact) {
  const Tile tile = sample_tile();
  ASSERT_FALSE(tile.voxels.empty());
  ASSERT_FALSE(tile.cells.empty());
  const std::string path = temp_path(tile_file_name(tile.info.index));
  write_tile(tile, path);
  expect_equal(read_tile(path), tile);
  std::remove(path.c_str());
}

TEST(TileFormat, EmptyTileRoundTrips) {
  Tile tile;
  tile.info.index = {-3, 7};
  tile.info.origin = {-192.0, 448.0, 0.0};
  const std::vector<uint8_t> bytes = encode_tile(tile);
  expect_equal(decode_tile(bytes.data(), bytes.size(), "mem"), tile);
}

TEST(TileFormat, HeaderInfoIsReadableWithoutThePayload) {
  const Tile tile = sample_tile();
  const std::vector<uint8_t> bytes = encode_tile(tile);
  const TileInfo info = decode_tile_info(bytes.data(), kTileHeaderSize, "mem");
  EXPECT_EQ(info.index, tile.info.index);
  EXPECT_EQ(info.origin, tile.info.origin);
}

TEST(TileFormat, ChecksumMismatchIsRefusedNamingTheFile) {
  std::vector<uint8_t> bytes = encode_tile(sample_tile());
  bytes[30] ^= 0x01;  // a bit of the origin's easting: decompresses fine, fails the CRC
  const std::string path = temp_path("bad_crc.mpt");
  write_bytes(path, bytes);
  const std::string error = error_of(path);
  EXPECT_THAT(error, HasSubstr(path));
  EXPECT_THAT(error, HasSubstr("checksum mismatch"));
  std::remove(path.c_str());
}

TEST(TileFormat, CorruptPayloadIsRefused) {
  std::vector<uint8_t> bytes = encode_tile(sample_tile());
  for (size_t i = kTileHeaderSize + 20; i < bytes.size(); i += 97) bytes[i] ^= 0x5a;
  const std::string path = temp_path("bad_payload.mpt");
  write_bytes(path, bytes);
  const std::string error = error_of(path);
  EXPECT_THAT(error, HasSubstr(path));
  EXPECT_THAT(error, ::testing::AnyOf(HasSubstr("checksum mismatch"), HasSubstr("corrupt")));
  std::remove(path.c_str());
}

TEST(TileFormat, TruncationIsRefusedNamingTheFile) {
  const std::vector<uint8_t> bytes = encode_tile(sample_tile());
  const std::string path = temp_path("truncated.mpt");
  for (size_t keep : {bytes.size() - 1, bytes.size() / 2, kTileHeaderSize, size_t{100}, size_t{3}}) {
    write_bytes(path, std::vector<uint8_t>(bytes.begin(), bytes.begin() + static_cast<long>(keep)));
    const std::string error = error_of(path);
    EXPECT_THAT(error, HasSubstr(path)) << keep;
    EXPECT_THAT(error, HasSubstr("truncated")) << keep;
  }
  std::remove(path.c_str());
}

TEST(TileFormat, TrailingBytesAreRefused) {
  std::vector<uint8_t> bytes = encode_tile(sample_tile());
  bytes.push_back(0);
  EXPECT_THROW(
      {
        try {
          decode_tile(bytes.data(), bytes.size(), "x.mpt");
        } catch (const std::runtime_error& e) {
          EXPECT_THAT(e.what(), HasSubstr("trailing"));
          throw;
        }
      },
      std::runtime_error);
}

TEST(TileFormat, WrongMagicAndVersionAreRefused) {
  const std::vector<uint8_t> good = encode_tile(sample_tile());
  std::vector<uint8_t> bad_magic = good;
  bad_magic[0] = 'X';
  const std::string path = temp_path("magic.mpt");
  write_bytes(path, bad_magic);
  EXPECT_THAT(error_of(path), HasSubstr("bad magic"));
  std::vector<uint8_t> bad_version = good;
  bad_version[8] = 2;
  write_bytes(path, bad_version);
  EXPECT_THAT(error_of(path), HasSubstr("unsupported format version 2"));
  std::remove(path.c_str());
}

TEST(TileFormat, MissingFileIsRefusedNamingTheFile) {
  const std::string path = temp_path("does_not_exist.mpt");
  EXPECT_THAT(error_of(path), HasSubstr(path));
  EXPECT_THAT(error_of(path), HasSubstr("cannot open"));
}

TEST(TileFormat, UnsortedVoxelsAreNotEncoded) {
  Tile tile;
  tile.voxels.resize(2);
  tile.voxels[0].index = {1, 0, 0};
  tile.voxels[1].index = {0, 0, 0};
  EXPECT_THROW(encode_tile(tile), std::invalid_argument);
}

}  // namespace
}  // namespace milepost::mapping
