#pragma once
// The on-disk tile format (version 3). All integers and floats little-endian.
//
//   header, 152 bytes, not compressed:
//     0  char[8]  magic "MPTILE\0\1"
//     8  u32      format version (3); older files are refused (rebuild the map)
//    12  u32      header size in bytes (152)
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
//   112  u64 x2   NDT layer size, uncompressed and compressed
//   128  u64 x2   intensity layer size, uncompressed and compressed
//   144  u32      CRC-32 (zlib's) of header bytes [0, 144) followed by both uncompressed layers
//   148  u32      reserved, 0
//   NDT layer, one zstd frame; uncompressed, each field as byte planes (all first bytes, then all
//   second bytes, ...), voxels in index order:
//     u16 x, as the difference to the previous voxel's x (sorted, so >= 0)
//     u16 y, as the difference to the previous voxel's y within the same x, else y itself
//     u32 z, zigzag of the difference to the previous voxel's z
//     u16 point count, saturated at 65535
//     f32 x3 mean, relative to the voxel's own corner (index * voxel size): float32 keeps the
//            mean to 2^-25 m (half a float32 step below 1 m) however far the tile is from 0
//     f32 x6 clamped covariance (xx, xy, xz, yy, yz, zz), m^2: relative error <= 2^-24
//   intensity layer, one zstd frame; uncompressed:
//     occupancy bitmap of the tile's n x n cells (n = tile size / cell size), row-major (y, then
//     x), bit i of the bitmap in bit (i % 8) of byte i / 8
//     then, as byte planes: u16 point count of every occupied cell in that order; then, for each
//     count class (1, 2, 3, 4, 5-8, 9-16, 17+; 0 counts as 1) in turn, u16 mean * 256 and then
//     u16 stddev * 256 of that class's cells in cell order
//   (quantization as in intensity_cell.hpp: the cells round-trip exactly)
#include "milepost/mapping/tile.hpp"

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace milepost::mapping {

constexpr uint32_t kTileFormatVersion = 3;
constexpr size_t kTileHeaderSize = 152;

// Throws std::invalid_argument when the tile cannot be represented: a voxel x or y index or a cell
// index outside the tile, more than 16384 x 16384 cells per tile, unsorted or duplicate entries.
std::vector<uint8_t> encode_tile(const Tile& tile, int zstd_level = 3);

// Throws std::runtime_error naming `source` (a file name, for messages) and the problem: bad magic,
// unsupported version, truncated data, trailing bytes, corrupt compressed data, inconsistent sizes,
// checksum mismatch.
Tile decode_tile(const uint8_t* data, size_t size, const std::string& source);

// Where a tile's bytes go: each layer's payload before and after compression, and the header.
struct TileEncodingSizes {
  uint64_t header = 0;
  uint64_t ndt_raw = 0;
  uint64_t ndt_compressed = 0;
  uint64_t intensity_raw = 0;
  uint64_t intensity_compressed = 0;
  uint64_t total() const { return header + ndt_compressed + intensity_compressed; }
};
TileEncodingSizes tile_encoding_sizes(const Tile& tile, int zstd_level = 3);

// Reads only the header (no decompression, no checksum): for a quick summary of a tile file.
TileInfo decode_tile_info(const uint8_t* data, size_t size, const std::string& source);

// Writes through a temporary file then renames, so a reader never sees a half-written tile.
void write_tile(const Tile& tile, const std::string& path, int zstd_level = 3);
Tile read_tile(const std::string& path);

// The file name of a tile in a map directory: "tile_<x>_<y>.mpt", e.g. "tile_9687_-12.mpt".
std::string tile_file_name(const TileIndex& index);

}  // namespace milepost::mapping
