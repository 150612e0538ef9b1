#pragma once
// The map manifest: `map.yaml` in a map directory, listing what the map is (UTM zone, resolutions,
// build time, source drives) and every tile with the CRC-32 of its whole file, so a map can be
// verified without trusting the tile files and a reader knows which tiles exist before loading any.
//
//   format_version: 1
//   utm_zone: 51
//   hemisphere: N
//   tile_size: 64
//   ndt_voxel_size: 0.8
//   intensity_cell_size: 0.125
//   build_time: "2024-05-01T06:00:00Z"
//   source_drives: [drive_a, drive_b]
//   intensity_band: {max_range: 40, max_height: 0.5}   # optional: maps built from drives
//   tiles:
//     - {x: 9687, y: -12, file: tile_9687_-12.mpt, crc32: "1a2b3c4d", voxels: 812, cells: 40961}
#include "milepost/mapping/tile.hpp"

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace milepost::mapping {

constexpr uint32_t kManifestFormatVersion = 1;
constexpr const char* kManifestFileName = "map.yaml";

enum class Hemisphere { North, South };

// The points the intensity layer was built from (DriveMapOptions::intensity_max_range_m and
// intensity_max_height_m), so a localizer can check that it compares the same road-surface band.
struct IntensityBand {
  double max_range_m = 0.0;   // horizontal distance from base_link, > 0
  double max_height_m = 0.0;  // body-frame z
};

// What the caller knows about a map that its tiles do not say.
struct ManifestInfo {
  int utm_zone = 0;                       // 1..60
  Hemisphere hemisphere = Hemisphere::North;
  std::string build_time;                 // ISO-8601, given by the caller (the library has no clock)
  std::vector<std::string> source_drives;
  // Absent for maps without a body frame (imported point clouds) and for manifests written before
  // the key existed; readers that do not know the key ignore it.
  std::optional<IntensityBand> intensity_band;
};

struct ManifestTile {
  TileIndex index;
  std::string file;       // relative to the map directory
  uint32_t crc32 = 0;     // zlib CRC-32 of the whole file
  uint64_t voxel_count = 0;
  uint64_t cell_count = 0;
};

struct MapManifest {
  uint32_t format_version = kManifestFormatVersion;
  ManifestInfo info;
  double tile_size = 0.0;            // m
  double ndt_voxel_size = 0.0;       // m
  double intensity_cell_size = 0.0;  // m
  std::vector<ManifestTile> tiles;   // in TileIndex order, each index once

  // Binary search; nullptr when the map has no such tile.
  const ManifestTile* find(const TileIndex& index) const;
};

// Writes every tile file (each through a temporary file and a rename) and then the manifest, so a
// directory whose manifest exists holds all the tiles it lists. The resolutions are the tiles'
// own; throws std::invalid_argument on no tiles, tiles that disagree on their resolutions, duplicate
// indices or an invalid ManifestInfo, and std::runtime_error on I/O failure.
MapManifest write_map(const std::string& dir, const std::vector<Tile>& tiles,
                      const ManifestInfo& info, int zstd_level = 3);

// Parses and validates `dir/map.yaml`. Throws std::runtime_error naming the file and the key
// (e.g. "tiles[3].crc32") on a missing or malformed entry.
MapManifest read_manifest(const std::string& dir);

// Reads one listed tile: checks the file CRC against the manifest, decodes it (which checks the
// tile's own checksum) and checks that the header agrees with the manifest. Throws
// std::runtime_error naming the file on any mismatch, or when the file is missing.
Tile read_map_tile(const std::string& dir, const MapManifest& manifest, const ManifestTile& entry);

// Checks every tile of the map as read_map_tile does; returns one message per problem, each naming
// the file (empty = the map is sound). A manifest that cannot be read is reported as a problem.
std::vector<std::string> verify_map(const std::string& dir);

}  // namespace milepost::mapping
