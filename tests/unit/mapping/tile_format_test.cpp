#include "milepost/mapping/tile_format.hpp"

#include "milepost/mapping/map_builder.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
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

void expect_same_info(const TileInfo& a, const TileInfo& b) {
  EXPECT_EQ(a.index, b.index);
  EXPECT_EQ(a.origin, b.origin);
  EXPECT_EQ(a.tile_size, b.tile_size);
  EXPECT_EQ(a.ndt.voxel_size, b.ndt.voxel_size);
  EXPECT_EQ(a.ndt.min_points, b.ndt.min_points);
  EXPECT_EQ(a.ndt.min_eigenvalue_ratio, b.ndt.min_eigenvalue_ratio);
  EXPECT_EQ(a.ndt.min_eigenvalue, b.ndt.min_eigenvalue);
  EXPECT_EQ(a.intensity.cell_size, b.intensity.cell_size);
  EXPECT_EQ(a.intensity.min_points, b.intensity.min_points);
}

// The stored representation (tile_format.hpp): indices and cells exact, counts exact below 65535,
// the mean as a float32 offset from its voxel's corner (offsets < 1 m: at most half a float32
// step, 2^-25 m, plus the double sum with the corner), the covariance as float32 (relative
// 2^-24 per element).
constexpr double kMeanTolerance = 0x1p-25 + 1e-12;
constexpr double kCovarianceRelativeTolerance = 0x1p-24;

void expect_stored(const Tile& decoded, const Tile& original) {
  expect_same_info(decoded.info, original.info);
  ASSERT_EQ(decoded.voxels.size(), original.voxels.size());
  for (size_t i = 0; i < original.voxels.size(); ++i) {
    const NdtVoxel& d = decoded.voxels[i];
    const NdtVoxel& o = original.voxels[i];
    EXPECT_EQ(d.index, o.index);
    EXPECT_EQ(d.count, std::min<uint32_t>(o.count, 65535u));
    for (int r = 0; r < 3; ++r) {
      EXPECT_LE(std::abs(d.mean(r) - o.mean(r)), kMeanTolerance) << "voxel " << i << " axis " << r;
      for (int c = 0; c < 3; ++c) {
        EXPECT_LE(std::abs(d.covariance(r, c) - o.covariance(r, c)),
                  kCovarianceRelativeTolerance * std::abs(o.covariance(r, c)))
            << "voxel " << i << " element " << r << c;
      }
    }
    EXPECT_EQ(d.covariance, d.covariance.transpose());
  }
  EXPECT_EQ(decoded.cells, original.cells);
}

void expect_equal(const Tile& a, const Tile& b) {
  expect_same_info(a.info, b.info);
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

TEST(TileFormat, RoundTripThroughAFileKeepsTheStoredPrecision) {
  const Tile tile = sample_tile();
  ASSERT_FALSE(tile.voxels.empty());
  ASSERT_FALSE(tile.cells.empty());
  const std::string path = temp_path(tile_file_name(tile.info.index));
  write_tile(tile, path);
  expect_stored(read_tile(path), tile);
  std::remove(path.c_str());
}

TEST(TileFormat, ADecodedTileRoundTripsBitExactly) {
  // What was read from a file is representable as is: writing it again changes nothing.
  const std::vector<uint8_t> first = encode_tile(sample_tile());
  const Tile once = decode_tile(first.data(), first.size(), "mem");
  const std::vector<uint8_t> second = encode_tile(once);
  EXPECT_EQ(second, first);
  expect_equal(decode_tile(second.data(), second.size(), "mem"), once);
}

TEST(TileFormat, StoredStatisticsAreTheSameAtUtmScaleAsAtTheOrigin) {
  // The same local points in a tile at the origin and in one at northing 3,460 km: the stored
  // local statistics agree to 1e-6 m (the float32 offsets are relative to the voxel, not UTM).
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Eigen::Vector4d> points(30000);
  for (auto& p : points) p = {20.0 + 6.0 * u(rng), 30.0 + 4.0 * u(rng), 1.0 + 2.0 * u(rng), 200.0 * u(rng)};
  const TileGrid grid(64.0);
  auto stored_at = [&](const Eigen::Vector3d& offset) {
    MapBuilder builder;
    for (const auto& p : points) {
      builder.add_point(offset.x() + p.x(), offset.y() + p.y(), offset.z() + p.z(), static_cast<float>(p.w()));
    }
    const std::vector<uint8_t> bytes = encode_tile(builder.build().at(0));
    return decode_tile(bytes.data(), bytes.size(), "mem");
  };
  const Tile near = stored_at(Eigen::Vector3d::Zero());
  const Tile far = stored_at(grid.origin_of(grid.index_of(620000.0, 3460000.0)));
  EXPECT_EQ(far.info.origin.y(), 3459968.0);
  ASSERT_EQ(near.voxels.size(), far.voxels.size());
  ASSERT_GT(near.voxels.size(), 50u);
  for (size_t i = 0; i < near.voxels.size(); ++i) {
    ASSERT_EQ(near.voxels[i].index, far.voxels[i].index);
    EXPECT_EQ(near.voxels[i].count, far.voxels[i].count);
    EXPECT_LE((near.voxels[i].mean - far.voxels[i].mean).cwiseAbs().maxCoeff(), 1e-6);
    EXPECT_LE((near.voxels[i].covariance - far.voxels[i].covariance).cwiseAbs().maxCoeff(), 1e-6);
  }
  EXPECT_EQ(near.cells.size(), far.cells.size());
}

TEST(TileFormat, VoxelCountSaturatesAt65535) {
  Tile tile;
  tile.voxels.resize(2);
  tile.voxels[0].index = {0, 0, -3};
  tile.voxels[0].count = 70000;
  tile.voxels[1].index = {79, 79, 1000};
  tile.voxels[1].count = 65535;
  const std::vector<uint8_t> bytes = encode_tile(tile);
  const Tile back = decode_tile(bytes.data(), bytes.size(), "mem");
  EXPECT_EQ(back.voxels[0].count, 65535u);
  EXPECT_EQ(back.voxels[1].count, 65535u);
  EXPECT_EQ(back.voxels[0].index, tile.voxels[0].index);
  EXPECT_EQ(back.voxels[1].index, tile.voxels[1].index);
}

TEST(TileFormat, IndicesOutsideTheTileAreNotEncoded) {
  Tile voxel_outside;
  voxel_outside.voxels.resize(1);
  voxel_outside.voxels[0].index = {80, 0, 0};  // 64 m / 0.8 m = 80 voxels per side
  EXPECT_THROW(encode_tile(voxel_outside), std::invalid_argument);
  voxel_outside.voxels[0].index = {0, -1, 0};
  EXPECT_THROW(encode_tile(voxel_outside), std::invalid_argument);
  Tile cell_outside;
  cell_outside.cells.resize(1);
  cell_outside.cells[0].index = {0, 512};  // 64 m / 0.125 m = 512 cells per side
  EXPECT_THROW(encode_tile(cell_outside), std::invalid_argument);
}

TEST(TileFormat, LayersAreStoredInSeparateFramesWhoseSizesAddUp) {
  const Tile tile = sample_tile();
  const TileEncodingSizes s = tile_encoding_sizes(tile);
  EXPECT_EQ(s.header, kTileHeaderSize);
  EXPECT_EQ(s.ndt_raw, tile.voxels.size() * 46);
  EXPECT_EQ(s.intensity_raw, 512u * 512u / 8u + tile.cells.size() * 6);
  EXPECT_EQ(s.total(), encode_tile(tile).size());
  EXPECT_LT(s.ndt_compressed, s.ndt_raw);
  EXPECT_LT(s.intensity_compressed, s.intensity_raw);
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
  ASSERT_GT(bytes.size(), kTileHeaderSize + 200);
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
  bad_version[8] = 4;
  write_bytes(path, bad_version);
  EXPECT_THAT(error_of(path), HasSubstr("unsupported format version 4"));
  std::remove(path.c_str());
}

TEST(TileFormat, OlderVersionFilesAreRefusedWithARebuildHint) {
  for (uint8_t version : {1, 2}) {
    std::vector<uint8_t> old = encode_tile(sample_tile());
    old[8] = version;
    const std::string path = temp_path("old_version.mpt");
    write_bytes(path, old);
    const std::string error = error_of(path);
    EXPECT_THAT(error, HasSubstr(path));
    EXPECT_THAT(error, HasSubstr("unsupported format version " + std::to_string(version) +
                                 " (this build reads 3; rebuild the map"));
    std::remove(path.c_str());
  }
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
