#include "milepost/mapping/manifest.hpp"

#include "milepost/mapping/tile_format.hpp"
#include "milepost/mcap/crc32.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <stdexcept>

namespace milepost::mapping {
namespace {

namespace fs = std::filesystem;

// Shortest text that parses back to the same double, so 0.8 is written "0.8", not 0.80000000000000004.
std::string format_double(double value) {
  char buf[64];
  const auto result = std::to_chars(buf, buf + sizeof(buf), value);
  return std::string(buf, result.ptr);
}

std::string format_crc(uint32_t crc) {
  char buf[9];
  std::snprintf(buf, sizeof(buf), "%08x", crc);
  return buf;
}

void write_file_atomically(const fs::path& path, const void* data, size_t size) {
  const fs::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error("'" + path.string() + "': cannot open " + tmp.string());
    out.write(static_cast<const char*>(data), static_cast<std::streamsize>(size));
    out.flush();
    if (!out) throw std::runtime_error("'" + path.string() + "': write failed");
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw std::runtime_error("'" + path.string() + "': cannot rename the temporary file into place");
  }
}

std::vector<uint8_t> read_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("map tile '" + path.string() + "': missing or unreadable");
  std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw std::runtime_error("map tile '" + path.string() + "': read failed");
  return bytes;
}

void validate_info(const ManifestInfo& info) {
  if (info.utm_zone < 1 || info.utm_zone > 60) {
    throw std::invalid_argument("map manifest: UTM zone " + std::to_string(info.utm_zone) +
                                " outside 1..60");
  }
  if (info.build_time.empty()) throw std::invalid_argument("map manifest: empty build time");
  if (info.intensity_band && (!(info.intensity_band->max_range_m > 0.0) ||
                              !std::isfinite(info.intensity_band->max_range_m) ||
                              !std::isfinite(info.intensity_band->max_height_m))) {
    throw std::invalid_argument("map manifest: intensity band range must be positive and finite, height finite");
  }
}

// Reads typed keys of a YAML map, naming the file and the key's path on any problem.
class ManifestReader {
 public:
  explicit ManifestReader(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void fail(const std::string& key, const std::string& problem) const {
    throw std::runtime_error("map manifest '" + file_ + "': key '" + key + "': " + problem);
  }

  YAML::Node require(const YAML::Node& parent, const std::string& name,
                     const std::string& key) const {
    if (!parent.IsMap()) fail(key, "parent is not a map");
    const YAML::Node node = parent[name];
    if (!node) fail(key, "missing");
    return node;
  }

  template <typename T>
  T get(const YAML::Node& parent, const std::string& name, const std::string& key) const {
    const YAML::Node node = require(parent, name, key);
    if (!node.IsScalar()) fail(key, "expected a scalar");
    try {
      return node.as<T>();
    } catch (const YAML::Exception&) {
      fail(key, "cannot parse '" + node.Scalar() + "'");
    }
  }

  double positive(const YAML::Node& parent, const std::string& name) const {
    const double v = get<double>(parent, name, name);
    if (!(v > 0.0) || !std::isfinite(v)) fail(name, "must be positive and finite");
    return v;
  }

  const std::string& file() const { return file_; }

 private:
  std::string file_;
};

}  // namespace

const ManifestTile* MapManifest::find(const TileIndex& index) const {
  const auto it = std::lower_bound(tiles.begin(), tiles.end(), index,
                                   [](const ManifestTile& t, const TileIndex& i) { return t.index < i; });
  return it != tiles.end() && it->index == index ? &*it : nullptr;
}

MapManifest write_map(const std::string& dir, const std::vector<Tile>& tiles,
                      const ManifestInfo& info, int zstd_level) {
  validate_info(info);
  if (tiles.empty()) throw std::invalid_argument("write_map: no tiles");
  MapManifest manifest;
  manifest.info = info;
  manifest.tile_size = tiles.front().info.tile_size;
  manifest.ndt_voxel_size = tiles.front().info.ndt.voxel_size;
  manifest.intensity_cell_size = tiles.front().info.intensity.cell_size;
  std::set<TileIndex> seen;
  for (const Tile& t : tiles) {
    const std::string name = tile_file_name(t.info.index);
    if (t.info.tile_size != manifest.tile_size || t.info.ndt.voxel_size != manifest.ndt_voxel_size ||
        t.info.intensity.cell_size != manifest.intensity_cell_size) {
      throw std::invalid_argument("write_map: " + name + " has other resolutions than the first tile");
    }
    if (!seen.insert(t.info.index).second) {
      throw std::invalid_argument("write_map: tile " + name + " given twice");
    }
  }

  fs::create_directories(dir);
  for (const Tile& t : tiles) {
    const std::vector<uint8_t> bytes = encode_tile(t, zstd_level);
    ManifestTile entry;
    entry.index = t.info.index;
    entry.file = tile_file_name(t.info.index);
    entry.crc32 = mcap::crc32(bytes.data(), bytes.size());
    entry.voxel_count = t.voxels.size();
    entry.cell_count = t.cells.size();
    write_file_atomically(fs::path(dir) / entry.file, bytes.data(), bytes.size());
    manifest.tiles.push_back(std::move(entry));
  }
  std::sort(manifest.tiles.begin(), manifest.tiles.end(),
            [](const ManifestTile& a, const ManifestTile& b) { return a.index < b.index; });

  YAML::Emitter out;
  out << YAML::BeginMap;
  out << YAML::Key << "format_version" << YAML::Value << manifest.format_version;
  out << YAML::Key << "utm_zone" << YAML::Value << info.utm_zone;
  out << YAML::Key << "hemisphere" << YAML::Value
      << (info.hemisphere == Hemisphere::North ? "N" : "S");
  out << YAML::Key << "tile_size" << YAML::Value << format_double(manifest.tile_size);
  out << YAML::Key << "ndt_voxel_size" << YAML::Value << format_double(manifest.ndt_voxel_size);
  out << YAML::Key << "intensity_cell_size" << YAML::Value
      << format_double(manifest.intensity_cell_size);
  out << YAML::Key << "build_time" << YAML::Value << YAML::DoubleQuoted << info.build_time;
  out << YAML::Key << "source_drives" << YAML::Value << YAML::BeginSeq;
  for (const std::string& d : info.source_drives) out << YAML::DoubleQuoted << d;
  out << YAML::EndSeq;
  if (info.intensity_band) {
    out << YAML::Key << "intensity_band" << YAML::Value << YAML::Flow << YAML::BeginMap;
    out << YAML::Key << "max_range" << YAML::Value << format_double(info.intensity_band->max_range_m);
    out << YAML::Key << "max_height" << YAML::Value << format_double(info.intensity_band->max_height_m);
    out << YAML::EndMap;
  }
  out << YAML::Key << "tiles" << YAML::Value << YAML::BeginSeq;
  for (const ManifestTile& t : manifest.tiles) {
    out << YAML::Flow << YAML::BeginMap;
    out << YAML::Key << "x" << YAML::Value << t.index.x;
    out << YAML::Key << "y" << YAML::Value << t.index.y;
    out << YAML::Key << "file" << YAML::Value << t.file;
    out << YAML::Key << "crc32" << YAML::Value << YAML::DoubleQuoted << format_crc(t.crc32);
    out << YAML::Key << "voxels" << YAML::Value << t.voxel_count;
    out << YAML::Key << "cells" << YAML::Value << t.cell_count;
    out << YAML::EndMap;
  }
  out << YAML::EndSeq << YAML::EndMap;
  if (!out.good()) throw std::runtime_error("write_map: YAML emitter: " + out.GetLastError());
  const std::string text = std::string(out.c_str()) + "\n";
  write_file_atomically(fs::path(dir) / kManifestFileName, text.data(), text.size());
  return manifest;
}

MapManifest read_manifest(const std::string& dir) {
  const std::string path = (fs::path(dir) / kManifestFileName).string();
  const ManifestReader r(path);
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw std::runtime_error("map manifest '" + path + "': missing or unreadable");
  } catch (const YAML::Exception& e) {
    throw std::runtime_error("map manifest '" + path + "': not valid YAML: " + e.what());
  }
  if (!root.IsMap()) throw std::runtime_error("map manifest '" + path + "': not a YAML map");

  MapManifest m;
  m.format_version = r.get<uint32_t>(root, "format_version", "format_version");
  if (m.format_version != kManifestFormatVersion) {
    r.fail("format_version", "unsupported version " + std::to_string(m.format_version));
  }
  m.info.utm_zone = r.get<int>(root, "utm_zone", "utm_zone");
  if (m.info.utm_zone < 1 || m.info.utm_zone > 60) r.fail("utm_zone", "outside 1..60");
  const std::string hemisphere = r.get<std::string>(root, "hemisphere", "hemisphere");
  if (hemisphere == "N") {
    m.info.hemisphere = Hemisphere::North;
  } else if (hemisphere == "S") {
    m.info.hemisphere = Hemisphere::South;
  } else {
    r.fail("hemisphere", "expected N or S, got '" + hemisphere + "'");
  }
  m.tile_size = r.positive(root, "tile_size");
  m.ndt_voxel_size = r.positive(root, "ndt_voxel_size");
  m.intensity_cell_size = r.positive(root, "intensity_cell_size");
  m.info.build_time = r.get<std::string>(root, "build_time", "build_time");
  if (m.info.build_time.empty()) r.fail("build_time", "empty");

  const YAML::Node drives = r.require(root, "source_drives", "source_drives");
  if (!drives.IsSequence()) r.fail("source_drives", "expected a list");
  for (size_t i = 0; i < drives.size(); ++i) {
    if (!drives[i].IsScalar()) r.fail("source_drives[" + std::to_string(i) + "]", "expected a string");
    m.info.source_drives.push_back(drives[i].Scalar());
  }
  if (const YAML::Node band = root["intensity_band"]) {
    if (!band.IsMap()) r.fail("intensity_band", "expected a map");
    IntensityBand b;
    b.max_range_m = r.get<double>(band, "max_range", "intensity_band.max_range");
    if (!(b.max_range_m > 0.0) || !std::isfinite(b.max_range_m)) {
      r.fail("intensity_band.max_range", "must be positive and finite");
    }
    b.max_height_m = r.get<double>(band, "max_height", "intensity_band.max_height");
    if (!std::isfinite(b.max_height_m)) r.fail("intensity_band.max_height", "must be finite");
    m.info.intensity_band = b;
  }

  const YAML::Node tiles = r.require(root, "tiles", "tiles");
  if (!tiles.IsSequence()) r.fail("tiles", "expected a list");
  for (size_t i = 0; i < tiles.size(); ++i) {
    const std::string key = "tiles[" + std::to_string(i) + "]";
    const YAML::Node t = tiles[i];
    if (!t.IsMap()) r.fail(key, "expected a map");
    ManifestTile e;
    e.index.x = r.get<int32_t>(t, "x", key + ".x");
    e.index.y = r.get<int32_t>(t, "y", key + ".y");
    e.file = r.get<std::string>(t, "file", key + ".file");
    if (e.file.empty() || e.file.find('/') != std::string::npos || e.file == "." || e.file == "..") {
      r.fail(key + ".file", "'" + e.file + "' is not a file name in the map directory");
    }
    const std::string crc = r.get<std::string>(t, "crc32", key + ".crc32");
    uint32_t value = 0;
    const auto parsed = std::from_chars(crc.data(), crc.data() + crc.size(), value, 16);
    if (crc.size() != 8 || parsed.ec != std::errc() || parsed.ptr != crc.data() + crc.size()) {
      r.fail(key + ".crc32", "expected 8 hex digits, got '" + crc + "'");
    }
    e.crc32 = value;
    e.voxel_count = r.get<uint64_t>(t, "voxels", key + ".voxels");
    e.cell_count = r.get<uint64_t>(t, "cells", key + ".cells");
    m.tiles.push_back(std::move(e));
  }
  std::sort(m.tiles.begin(), m.tiles.end(),
            [](const ManifestTile& a, const ManifestTile& b) { return a.index < b.index; });
  for (size_t i = 1; i < m.tiles.size(); ++i) {
    if (m.tiles[i].index == m.tiles[i - 1].index) {
      r.fail("tiles", "tile (" + std::to_string(m.tiles[i].index.x) + ", " +
                          std::to_string(m.tiles[i].index.y) + ") listed twice");
    }
  }
  return m;
}

Tile read_map_tile(const std::string& dir, const MapManifest& manifest, const ManifestTile& entry) {
  const fs::path path = fs::path(dir) / entry.file;
  const std::string name = path.string();
  const std::vector<uint8_t> bytes = read_file(path);
  const uint32_t crc = mcap::crc32(bytes.data(), bytes.size());
  if (crc != entry.crc32) {
    throw std::runtime_error("map tile '" + name + "': file CRC-32 " + format_crc(crc) +
                             " does not match the manifest's " + format_crc(entry.crc32));
  }
  Tile tile = decode_tile(bytes.data(), bytes.size(), name);
  const auto mismatch = [&](const std::string& what) {
    throw std::runtime_error("map tile '" + name + "': " + what + " does not match the manifest");
  };
  if (tile.info.index != entry.index) mismatch("tile index");
  if (tile.voxels.size() != entry.voxel_count) mismatch("voxel count");
  if (tile.cells.size() != entry.cell_count) mismatch("cell count");
  if (tile.info.tile_size != manifest.tile_size) mismatch("tile size");
  if (tile.info.ndt.voxel_size != manifest.ndt_voxel_size) mismatch("NDT voxel size");
  if (tile.info.intensity.cell_size != manifest.intensity_cell_size) mismatch("intensity cell size");
  return tile;
}

std::vector<std::string> verify_map(const std::string& dir) {
  std::vector<std::string> problems;
  MapManifest manifest;
  try {
    manifest = read_manifest(dir);
  } catch (const std::runtime_error& e) {
    problems.emplace_back(e.what());
    return problems;
  }
  for (const ManifestTile& entry : manifest.tiles) {
    try {
      read_map_tile(dir, manifest, entry);
    } catch (const std::runtime_error& e) {
      problems.emplace_back(e.what());
    }
  }
  return problems;
}

}  // namespace milepost::mapping
