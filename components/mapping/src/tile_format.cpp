#include "milepost/mapping/tile_format.hpp"

#include "milepost/mcap/crc32.hpp"

#include <zstd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <type_traits>
#include <stdexcept>

namespace milepost::mapping {
namespace {

constexpr char kMagic[8] = {'M', 'P', 'T', 'I', 'L', 'E', '\0', '\1'};
constexpr size_t kCrcOffset = 144;
// Bytes per voxel and per occupied cell in the uncompressed layers.
constexpr size_t kVoxelRecordSize = 2 + 2 + 4 + 2 + 3 * 4 + 6 * 4;
constexpr size_t kCellRecordSize = 3 * 2;
constexpr int64_t kMaxCellsPerSide = 16384;

// The format is little-endian and the fields are copied as they lie in memory.
static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "tile format code assumes little-endian");

// Byte writer and reader over the fixed-size fields; callers check sizes before reading.
class ByteWriter {
 public:
  explicit ByteWriter(std::vector<uint8_t>* out) : out_(out) {}
  template <typename T>
  void put(T value) {
    static_assert(std::is_arithmetic_v<T>);
    uint8_t bytes[sizeof(T)];
    std::memcpy(bytes, &value, sizeof(T));
    out_->insert(out_->end(), bytes, bytes + sizeof(T));
  }

 private:
  std::vector<uint8_t>* out_;
};

class ByteReader {
 public:
  explicit ByteReader(const uint8_t* data) : data_(data) {}
  template <typename T>
  T get() {
    T value;
    std::memcpy(&value, data_ + pos_, sizeof(T));  // callers check sizes before reading
    pos_ += sizeof(T);
    return value;
  }

 private:
  const uint8_t* data_;
  size_t pos_ = 0;
};

[[noreturn]] void fail(const std::string& source, const std::string& problem) {
  throw std::runtime_error("map tile '" + source + "': " + problem);
}

std::string hex32(uint32_t v) {
  char buf[16];
  std::snprintf(buf, sizeof(buf), "0x%08x", v);
  return buf;
}

struct Header {
  TileInfo info;
  uint64_t voxel_count = 0;
  uint64_t cell_count = 0;
  uint64_t ndt_size = 0;
  uint64_t ndt_compressed = 0;
  uint64_t intensity_size = 0;
  uint64_t intensity_compressed = 0;
  uint32_t crc = 0;
};

// Cells (or voxels) along a tile side; 0 when the sizes do not divide into a whole number.
int64_t per_side(double tile_size, double resolution) {
  if (!(tile_size > 0.0) || !(resolution > 0.0) || !std::isfinite(tile_size) || !std::isfinite(resolution)) return 0;
  const double ratio = tile_size / resolution;
  if (!(ratio < 1e9)) return 0;
  const double n = std::round(ratio);
  if (n < 1.0 || std::abs(ratio - n) > 1e-9 * ratio) return 0;
  return static_cast<int64_t>(n);
}

uint64_t bitmap_bytes(int64_t cells_per_side) {
  const uint64_t n = static_cast<uint64_t>(cells_per_side);
  return (n * n + 7) / 8;
}

// Fields as byte planes: zstd finds the runs in the high bytes of neighbouring values.
template <typename T, typename F>
void put_planes(std::vector<uint8_t>* out, size_t n, F value_of) {
  static_assert(std::is_arithmetic_v<T>);
  const size_t base = out->size();
  out->resize(base + n * sizeof(T));
  uint8_t* planes = out->data() + base;
  for (size_t i = 0; i < n; ++i) {
    const T v = value_of(i);
    uint8_t b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    for (size_t k = 0; k < sizeof(T); ++k) planes[k * n + i] = b[k];
  }
}

// Reads element i of a plane group of n elements that starts at `planes`.
template <typename T>
T get_plane(const uint8_t* planes, size_t n, size_t i) {
  uint8_t b[sizeof(T)];
  for (size_t k = 0; k < sizeof(T); ++k) b[k] = planes[k * n + i];
  T v;
  std::memcpy(&v, b, sizeof(T));
  return v;
}

uint32_t zigzag32(int32_t v) {
  return (static_cast<uint32_t>(v) << 1) ^ static_cast<uint32_t>(-static_cast<int32_t>(static_cast<uint32_t>(v) >> 31));
}
int32_t unzigzag32(uint32_t u) { return static_cast<int32_t>((u >> 1) ^ (~(u & 1u) + 1u)); }

std::vector<uint8_t> encode_ndt_layer(const Tile& tile) {
  const std::vector<NdtVoxel>& v = tile.voxels;
  const size_t n = v.size();
  const double vs = tile.info.ndt.voxel_size;
  std::vector<uint8_t> out;
  out.reserve(n * kVoxelRecordSize);
  put_planes<uint16_t>(&out, n, [&](size_t i) {
    return static_cast<uint16_t>(v[i].index.x - (i > 0 ? v[i - 1].index.x : 0));
  });
  put_planes<uint16_t>(&out, n, [&](size_t i) {
    return static_cast<uint16_t>(v[i].index.y - (i > 0 && v[i - 1].index.x == v[i].index.x ? v[i - 1].index.y : 0));
  });
  put_planes<uint32_t>(&out, n, [&](size_t i) {
    const int64_t d = static_cast<int64_t>(v[i].index.z) - (i > 0 ? v[i - 1].index.z : 0);
    return zigzag32(static_cast<int32_t>(static_cast<uint32_t>(d)));
  });
  put_planes<uint16_t>(&out, n, [&](size_t i) {
    return static_cast<uint16_t>(std::min<uint32_t>(v[i].count, std::numeric_limits<uint16_t>::max()));
  });
  for (int axis = 0; axis < 3; ++axis) {
    put_planes<float>(&out, n, [&](size_t i) {
      const int32_t idx = axis == 0 ? v[i].index.x : axis == 1 ? v[i].index.y : v[i].index.z;
      return static_cast<float>(v[i].mean(axis) - static_cast<double>(idx) * vs);
    });
  }
  constexpr int kCov[6][2] = {{0, 0}, {0, 1}, {0, 2}, {1, 1}, {1, 2}, {2, 2}};
  for (const auto& rc : kCov) {
    put_planes<float>(&out, n, [&](size_t i) { return static_cast<float>(v[i].covariance(rc[0], rc[1])); });
  }
  return out;
}

void decode_ndt_layer(const uint8_t* p, const TileInfo& info, std::vector<NdtVoxel>* voxels) {
  std::vector<NdtVoxel>& v = *voxels;
  const size_t n = v.size();
  const double vs = info.ndt.voxel_size;
  const uint8_t* xs = p;
  const uint8_t* ys = xs + 2 * n;
  const uint8_t* zs = ys + 2 * n;
  const uint8_t* counts = zs + 4 * n;
  const uint8_t* means = counts + 2 * n;
  const uint8_t* covs = means + 12 * n;
  int32_t x = 0, y = 0, z = 0;
  for (size_t i = 0; i < n; ++i) {
    const int32_t dx = get_plane<uint16_t>(xs, n, i);
    const int32_t dy = get_plane<uint16_t>(ys, n, i);
    x += dx;
    y = dx == 0 && i > 0 ? y + dy : dy;
    z = static_cast<int32_t>(static_cast<uint32_t>(z) + static_cast<uint32_t>(unzigzag32(get_plane<uint32_t>(zs, n, i))));
    NdtVoxel& out = v[i];
    out.index = {x, y, z};
    out.count = get_plane<uint16_t>(counts, n, i);
    for (int axis = 0; axis < 3; ++axis) {
      const int32_t idx = axis == 0 ? x : axis == 1 ? y : z;
      out.mean(axis) = static_cast<double>(idx) * vs + static_cast<double>(get_plane<float>(means + axis * 4 * n, n, i));
    }
    double c[6];
    for (int k = 0; k < 6; ++k) c[k] = static_cast<double>(get_plane<float>(covs + k * 4 * n, n, i));
    out.covariance << c[0], c[1], c[2], c[1], c[3], c[4], c[2], c[4], c[5];
  }
}

// Cells grouped by point count for the mean and stddev planes: a cell's count says much about
// the low bits of its quantized statistics (one point: a whole reading and no spread; two: halves),
// which zstd finds when like cells lie together.
constexpr int kCountClasses = 7;
int count_class(uint16_t count) {
  if (count <= 1) return 0;
  if (count <= 4) return count - 1;
  if (count <= 8) return 4;
  if (count <= 16) return 5;
  return 6;
}

// Positions of the cells of each count class, in cell order.
std::vector<std::vector<uint32_t>> cells_by_class(const std::vector<IntensityCell>& c) {
  std::vector<std::vector<uint32_t>> out(kCountClasses);
  for (size_t i = 0; i < c.size(); ++i) out[static_cast<size_t>(count_class(c[i].count))].push_back(static_cast<uint32_t>(i));
  return out;
}

std::vector<uint8_t> encode_intensity_layer(const Tile& tile, int64_t side) {
  const std::vector<IntensityCell>& c = tile.cells;
  const size_t n = c.size();
  std::vector<uint8_t> out(bitmap_bytes(side), 0);
  out.reserve(out.size() + n * kCellRecordSize);
  for (const IntensityCell& cell : c) {
    const uint64_t bit = static_cast<uint64_t>(cell.index.y) * static_cast<uint64_t>(side) +
                         static_cast<uint64_t>(cell.index.x);
    out[bit / 8] = static_cast<uint8_t>(out[bit / 8] | (1u << (bit % 8)));
  }
  put_planes<uint16_t>(&out, n, [&](size_t i) { return c[i].count; });
  for (const std::vector<uint32_t>& group : cells_by_class(c)) {
    put_planes<uint16_t>(&out, group.size(), [&](size_t i) { return c[group[i]].mean_q; });
    put_planes<uint16_t>(&out, group.size(), [&](size_t i) { return c[group[i]].stddev_q; });
  }
  return out;
}

// False when the bitmap does not hold exactly cells->size() occupied cells.
bool decode_intensity_layer(const uint8_t* p, int64_t side, std::vector<IntensityCell>* cells) {
  std::vector<IntensityCell>& c = *cells;
  const size_t n = c.size();
  const uint64_t bits = static_cast<uint64_t>(side) * static_cast<uint64_t>(side);
  size_t k = 0;
  for (uint64_t byte = 0; byte < (bits + 7) / 8; ++byte) {
    uint8_t b = p[byte];
    while (b != 0) {
      const int low = __builtin_ctz(b);
      b = static_cast<uint8_t>(b & (b - 1));
      const uint64_t bit = byte * 8 + static_cast<uint64_t>(low);
      if (bit >= bits || k >= n) return false;
      c[k++].index = {static_cast<int32_t>(bit % static_cast<uint64_t>(side)),
                      static_cast<int32_t>(bit / static_cast<uint64_t>(side))};
    }
  }
  if (k != n) return false;
  const uint8_t* values = p + bitmap_bytes(side);
  for (size_t i = 0; i < n; ++i) c[i].count = get_plane<uint16_t>(values, n, i);
  values += 2 * n;
  for (const std::vector<uint32_t>& group : cells_by_class(c)) {
    const size_t g = group.size();
    for (size_t i = 0; i < g; ++i) {
      c[group[i]].mean_q = get_plane<uint16_t>(values, g, i);
      c[group[i]].stddev_q = get_plane<uint16_t>(values + 2 * g, g, i);
    }
    values += 4 * g;
  }
  return true;
}

std::vector<uint8_t> compress(const std::vector<uint8_t>& raw, int level) {
  std::vector<uint8_t> out(ZSTD_compressBound(raw.size()));
  const size_t size = ZSTD_compress(out.data(), out.size(), raw.data(), raw.size(), level);
  if (ZSTD_isError(size)) throw std::runtime_error(std::string("encode_tile: zstd: ") + ZSTD_getErrorName(size));
  out.resize(size);
  return out;
}

std::vector<uint8_t> decompress(const uint8_t* data, uint64_t size, uint64_t expected, const char* layer,
                                const std::string& source) {
  const unsigned long long frame_size = ZSTD_getFrameContentSize(data, size);
  if (frame_size == ZSTD_CONTENTSIZE_ERROR || frame_size != expected) {
    fail(source, std::string("corrupt compressed ") + layer + " layer (zstd frame does not match the header)");
  }
  std::vector<uint8_t> raw(expected);
  const size_t got = ZSTD_decompress(raw.data(), raw.size(), data, size);
  if (ZSTD_isError(got)) {
    fail(source, std::string("corrupt compressed ") + layer + " layer: " + ZSTD_getErrorName(got));
  }
  if (got != expected) {
    fail(source, std::string("corrupt compressed ") + layer + " layer: " + std::to_string(got) +
                     " bytes, expected " + std::to_string(expected));
  }
  return raw;
}

Header parse_header(const uint8_t* data, size_t size, const std::string& source) {
  if (size < sizeof(kMagic) || std::memcmp(data, kMagic, sizeof(kMagic)) != 0) {
    if (size < sizeof(kMagic)) {
      fail(source, "truncated: " + std::to_string(size) + " bytes, shorter than the header");
    }
    fail(source, "bad magic: not a milepost map tile");
  }
  if (size < kTileHeaderSize) {
    fail(source, "truncated: " + std::to_string(size) + " bytes, the header alone is " +
                     std::to_string(kTileHeaderSize));
  }
  ByteReader r(data + sizeof(kMagic));
  const uint32_t version = r.get<uint32_t>();
  if (version != kTileFormatVersion) {
    fail(source, "unsupported format version " + std::to_string(version) + " (this build reads " +
                     std::to_string(kTileFormatVersion) +
                     (version < kTileFormatVersion ? "; rebuild the map with milepost-map build)" : ")"));
  }
  const uint32_t header_size = r.get<uint32_t>();
  if (header_size != kTileHeaderSize) {
    fail(source, "bad header size " + std::to_string(header_size));
  }
  Header h;
  h.info.index.x = r.get<int32_t>();
  h.info.index.y = r.get<int32_t>();
  for (int i = 0; i < 3; ++i) h.info.origin(i) = r.get<double>();
  h.info.tile_size = r.get<double>();
  h.info.ndt.voxel_size = r.get<double>();
  h.info.intensity.cell_size = r.get<double>();
  h.info.ndt.min_eigenvalue_ratio = r.get<double>();
  h.info.ndt.min_eigenvalue = r.get<double>();
  h.info.ndt.min_points = r.get<uint32_t>();
  h.info.intensity.min_points = r.get<uint32_t>();
  h.voxel_count = r.get<uint64_t>();
  h.cell_count = r.get<uint64_t>();
  h.ndt_size = r.get<uint64_t>();
  h.ndt_compressed = r.get<uint64_t>();
  h.intensity_size = r.get<uint64_t>();
  h.intensity_compressed = r.get<uint64_t>();
  h.crc = r.get<uint32_t>();
  return h;
}

}  // namespace

static_assert(sizeof(double) == 8 && std::numeric_limits<double>::is_iec559);

namespace {

struct EncodedLayers {
  std::vector<uint8_t> ndt, intensity;
};

EncodedLayers encode_layers(const Tile& tile) {
  const int64_t voxels_per_side = per_side(tile.info.tile_size, tile.info.ndt.voxel_size);
  const int64_t cells_per_side = per_side(tile.info.tile_size, tile.info.intensity.cell_size);
  if (voxels_per_side < 1 || voxels_per_side > 65535 || cells_per_side < 1 || cells_per_side > kMaxCellsPerSide) {
    throw std::invalid_argument("encode_tile: tile size " + std::to_string(tile.info.tile_size) +
                                " m is not a whole multiple of the voxel and cell sizes, or holds more than "
                                "65535 voxels or " + std::to_string(kMaxCellsPerSide) + " cells per side");
  }
  for (size_t i = 0; i < tile.voxels.size(); ++i) {
    const VoxelIndex& v = tile.voxels[i].index;
    if (v.x < 0 || v.y < 0 || v.x >= voxels_per_side || v.y >= voxels_per_side) {
      throw std::invalid_argument("encode_tile: voxel index (" + std::to_string(v.x) + ", " + std::to_string(v.y) +
                                  ") outside the tile's " + std::to_string(voxels_per_side) + " x " +
                                  std::to_string(voxels_per_side));
    }
    if (i > 0 && !(tile.voxels[i - 1].index < v)) {
      throw std::invalid_argument("encode_tile: voxels not sorted by index or duplicated");
    }
  }
  for (size_t i = 0; i < tile.cells.size(); ++i) {
    const CellIndex& c = tile.cells[i].index;
    if (c.x < 0 || c.y < 0 || c.x >= cells_per_side || c.y >= cells_per_side) {
      throw std::invalid_argument("encode_tile: cell index (" + std::to_string(c.x) + ", " + std::to_string(c.y) +
                                  ") outside the tile's " + std::to_string(cells_per_side) + " x " +
                                  std::to_string(cells_per_side));
    }
    if (i > 0 && !(tile.cells[i - 1].index < c)) {
      throw std::invalid_argument("encode_tile: cells not sorted by index or duplicated");
    }
  }
  return {encode_ndt_layer(tile), encode_intensity_layer(tile, cells_per_side)};
}

}  // namespace

static_assert(sizeof(float) == 4 && std::numeric_limits<float>::is_iec559);

std::vector<uint8_t> encode_tile(const Tile& tile, int zstd_level) {
  const EncodedLayers layers = encode_layers(tile);
  const std::vector<uint8_t> ndt = compress(layers.ndt, zstd_level);
  const std::vector<uint8_t> intensity = compress(layers.intensity, zstd_level);

  std::vector<uint8_t> out;
  out.reserve(kTileHeaderSize + ndt.size() + intensity.size());
  out.insert(out.end(), kMagic, kMagic + sizeof(kMagic));
  ByteWriter h(&out);
  const TileInfo& info = tile.info;
  h.put(kTileFormatVersion);
  h.put(static_cast<uint32_t>(kTileHeaderSize));
  h.put(info.index.x);
  h.put(info.index.y);
  for (int i = 0; i < 3; ++i) h.put(info.origin(i));
  h.put(info.tile_size);
  h.put(info.ndt.voxel_size);
  h.put(info.intensity.cell_size);
  h.put(info.ndt.min_eigenvalue_ratio);
  h.put(info.ndt.min_eigenvalue);
  h.put(info.ndt.min_points);
  h.put(info.intensity.min_points);
  h.put(static_cast<uint64_t>(tile.voxels.size()));
  h.put(static_cast<uint64_t>(tile.cells.size()));
  h.put(static_cast<uint64_t>(layers.ndt.size()));
  h.put(static_cast<uint64_t>(ndt.size()));
  h.put(static_cast<uint64_t>(layers.intensity.size()));
  h.put(static_cast<uint64_t>(intensity.size()));
  mcap::Crc32 crc;
  crc.update(out.data(), kCrcOffset);
  crc.update(layers.ndt.data(), layers.ndt.size());
  crc.update(layers.intensity.data(), layers.intensity.size());
  h.put(crc.value());
  h.put(uint32_t{0});
  out.insert(out.end(), ndt.begin(), ndt.end());
  out.insert(out.end(), intensity.begin(), intensity.end());
  return out;
}

TileEncodingSizes tile_encoding_sizes(const Tile& tile, int zstd_level) {
  const EncodedLayers layers = encode_layers(tile);
  TileEncodingSizes s;
  s.header = kTileHeaderSize;
  s.ndt_raw = layers.ndt.size();
  s.ndt_compressed = compress(layers.ndt, zstd_level).size();
  s.intensity_raw = layers.intensity.size();
  s.intensity_compressed = compress(layers.intensity, zstd_level).size();
  return s;
}

TileInfo decode_tile_info(const uint8_t* data, size_t size, const std::string& source) {
  return parse_header(data, size, source).info;
}

Tile decode_tile(const uint8_t* data, size_t size, const std::string& source) {
  const Header h = parse_header(data, size, source);
  const uint64_t available = size - kTileHeaderSize;
  if (h.ndt_compressed > available || h.intensity_compressed > available - h.ndt_compressed) {
    fail(source, "truncated: " + std::to_string(size) + " bytes, the header promises " +
                     std::to_string(kTileHeaderSize + h.ndt_compressed + h.intensity_compressed));
  }
  const uint64_t used = h.ndt_compressed + h.intensity_compressed;
  if (used < available) {
    fail(source, std::to_string(available - used) + " trailing bytes after the tile");
  }
  const int64_t voxels_per_side = per_side(h.info.tile_size, h.info.ndt.voxel_size);
  const int64_t cells_per_side = per_side(h.info.tile_size, h.info.intensity.cell_size);
  if (voxels_per_side < 1 || voxels_per_side > 65535 || cells_per_side < 1 || cells_per_side > kMaxCellsPerSide) {
    fail(source, "inconsistent header: tile size " + std::to_string(h.info.tile_size) +
                     " m does not divide into the voxel and cell sizes");
  }
  const uint64_t max_records = std::numeric_limits<uint64_t>::max() / kVoxelRecordSize / 4;
  if (h.voxel_count > max_records || h.ndt_size != h.voxel_count * kVoxelRecordSize) {
    fail(source, "inconsistent header: an NDT layer of " + std::to_string(h.ndt_size) + " bytes does not hold " +
                     std::to_string(h.voxel_count) + " voxels");
  }
  const uint64_t cells_max = static_cast<uint64_t>(cells_per_side) * static_cast<uint64_t>(cells_per_side);
  if (h.cell_count > cells_max ||
      h.intensity_size != bitmap_bytes(cells_per_side) + h.cell_count * kCellRecordSize) {
    fail(source, "inconsistent header: an intensity layer of " + std::to_string(h.intensity_size) +
                     " bytes does not hold " + std::to_string(h.cell_count) + " cells");
  }
  const uint8_t* frames = data + kTileHeaderSize;
  const std::vector<uint8_t> ndt = decompress(frames, h.ndt_compressed, h.ndt_size, "NDT", source);
  const std::vector<uint8_t> intensity =
      decompress(frames + h.ndt_compressed, h.intensity_compressed, h.intensity_size, "intensity", source);
  mcap::Crc32 crc;
  crc.update(data, kCrcOffset);
  crc.update(ndt.data(), ndt.size());
  crc.update(intensity.data(), intensity.size());
  if (crc.value() != h.crc) {
    fail(source, "checksum mismatch: stored " + hex32(h.crc) + ", computed " + hex32(crc.value()));
  }

  Tile tile;
  tile.info = h.info;
  tile.voxels.resize(h.voxel_count);
  tile.cells.resize(h.cell_count);
  decode_ndt_layer(ndt.data(), tile.info, &tile.voxels);
  if (!decode_intensity_layer(intensity.data(), cells_per_side, &tile.cells)) {
    fail(source, "inconsistent intensity layer: the occupancy bitmap does not hold " +
                     std::to_string(h.cell_count) + " cells");
  }
  tile.build_index();
  return tile;
}

void write_tile(const Tile& tile, const std::string& path, int zstd_level) {
  const std::vector<uint8_t> bytes = encode_tile(tile, zstd_level);
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error("map tile '" + path + "': cannot open " + tmp + " for writing");
    out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
    out.flush();
    if (!out) throw std::runtime_error("map tile '" + path + "': write failed");
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    throw std::runtime_error("map tile '" + path + "': cannot rename " + tmp + " into place");
  }
}

Tile read_tile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path, "cannot open for reading");
  const std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                                   std::istreambuf_iterator<char>());
  if (in.bad()) fail(path, "read failed");
  return decode_tile(bytes.data(), bytes.size(), path);
}

std::string tile_file_name(const TileIndex& index) {
  return "tile_" + std::to_string(index.x) + "_" + std::to_string(index.y) + ".mpt";
}

}  // namespace milepost::mapping
