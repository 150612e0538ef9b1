#pragma once
// The on-disk tile format (version 1). All integers and floats little-endian.
//
//   header, 136 bytes, not compressed:
//     0  char[8]  magic "MPTILE\0\1"
//     8  u32      format version (1)
//    12  u32      header size in bytes (136)
//    16  i32 x2   tile index (x, y)
//    24  f64 x3   tile origin (easting, northing, up), m
//    48  f64      tile size, m
//    56  f64      NDT voxel size, m
//    64  f64      intensity cell size, m
//    72  f64      eigenvalue clamping ratio
//    80  f64      eigenvalue floor, m^2
//    88  u32      NDT minimum points per voxel
//    92  u32      intensity minimum points per cell
//    96  u64      voxel count
//   104  u64      cell count
//   112  u64      payload size, uncompressed
//   120  u64      payload size, compressed
//   128  u32      CRC-32 (zlib's) of header bytes [0, 128) followed by the uncompressed payload
//   132  u32      reserved, 0
//   payload, one zstd frame; uncompressed:
//     voxel count x 88 bytes: i32 x3 voxel index, u32 point count, f64 x3 mean (relative to the
//                             tile origin), f64 x6 clamped covariance (xx, xy, xz, yy, yz, zz)
//     cell count  x 10 bytes: u16 x2 cell index (x, y), u16 count, u16 mean * 256, u16 stddev * 256
#include "milepost/mapping/tile.hpp"

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace milepost::mapping {

constexpr uint32_t kTileFormatVersion = 1;
constexpr size_t kTileHeaderSize = 136;

// Throws std::invalid_argument when the tile cannot be represented (a cell index outside
// [0, 65535], unsorted or duplicate entries).
std::vector<uint8_t> encode_tile(const Tile& tile, int zstd_level = 3);

// Throws std::runtime_error naming `source` (a file name, for messages) and the problem: bad magic,
// unsupported version, truncated data, trailing bytes, corrupt compressed data, inconsistent sizes,
// checksum mismatch.
Tile decode_tile(const uint8_t* data, size_t size, const std::string& source);

// Reads only the header (no decompression, no checksum): for a quick summary of a tile file.
TileInfo decode_tile_info(const uint8_t* data, size_t size, const std::string& source);

// Writes through a temporary file then renames, so a reader never sees a half-written tile.
void write_tile(const Tile& tile, const std::string& path, int zstd_level = 3);
Tile read_tile(const std::string& path);

// The file name of a tile in a map directory: "tile_<x>_<y>.mpt", e.g. "tile_9687_-12.mpt".
std::string tile_file_name(const TileIndex& index);

}  // namespace milepost::mapping
