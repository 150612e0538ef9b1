#include "milepost/mapping/tile_format.hpp"

#include "milepost/mcap/crc32.hpp"

#include <zstd.h>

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
constexpr size_t kCrcOffset = 128;
constexpr size_t kVoxelRecordSize = 88;
constexpr size_t kCellRecordSize = 10;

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
  uint64_t payload_size = 0;
  uint64_t compressed_size = 0;
  uint32_t crc = 0;
};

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
                     std::to_string(kTileFormatVersion) + ")");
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
  h.payload_size = r.get<uint64_t>();
  h.compressed_size = r.get<uint64_t>();
  h.crc = r.get<uint32_t>();
  return h;
}

}  // namespace

static_assert(sizeof(double) == 8 && std::numeric_limits<double>::is_iec559);

std::vector<uint8_t> encode_tile(const Tile& tile, int zstd_level) {
  for (size_t i = 1; i < tile.voxels.size(); ++i) {
    if (!(tile.voxels[i - 1].index < tile.voxels[i].index)) {
      throw std::invalid_argument("encode_tile: voxels not sorted by index or duplicated");
    }
  }
  for (size_t i = 0; i < tile.cells.size(); ++i) {
    const CellIndex& c = tile.cells[i].index;
    if (c.x < 0 || c.y < 0 || c.x > 65535 || c.y > 65535) {
      throw std::invalid_argument("encode_tile: cell index outside [0, 65535]");
    }
    if (i > 0 && !(tile.cells[i - 1].index < c)) {
      throw std::invalid_argument("encode_tile: cells not sorted by index or duplicated");
    }
  }

  std::vector<uint8_t> payload;
  payload.reserve(tile.voxels.size() * kVoxelRecordSize + tile.cells.size() * kCellRecordSize);
  ByteWriter p(&payload);
  for (const NdtVoxel& v : tile.voxels) {
    p.put(v.index.x);
    p.put(v.index.y);
    p.put(v.index.z);
    p.put(v.count);
    for (int i = 0; i < 3; ++i) p.put(v.mean(i));
    p.put(v.covariance(0, 0));
    p.put(v.covariance(0, 1));
    p.put(v.covariance(0, 2));
    p.put(v.covariance(1, 1));
    p.put(v.covariance(1, 2));
    p.put(v.covariance(2, 2));
  }
  for (const IntensityCell& c : tile.cells) {
    p.put(static_cast<uint16_t>(c.index.x));
    p.put(static_cast<uint16_t>(c.index.y));
    p.put(c.count);
    p.put(c.mean_q);
    p.put(c.stddev_q);
  }

  std::vector<uint8_t> compressed(ZSTD_compressBound(payload.size()));
  const size_t csize =
      ZSTD_compress(compressed.data(), compressed.size(), payload.data(), payload.size(), zstd_level);
  if (ZSTD_isError(csize)) {
    throw std::runtime_error(std::string("encode_tile: zstd: ") + ZSTD_getErrorName(csize));
  }
  compressed.resize(csize);

  std::vector<uint8_t> out;
  out.reserve(kTileHeaderSize + csize);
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
  h.put(static_cast<uint64_t>(payload.size()));
  h.put(static_cast<uint64_t>(csize));
  mcap::Crc32 crc;
  crc.update(out.data(), kCrcOffset);
  crc.update(payload.data(), payload.size());
  h.put(crc.value());
  h.put(uint32_t{0});
  out.insert(out.end(), compressed.begin(), compressed.end());
  return out;
}

TileInfo decode_tile_info(const uint8_t* data, size_t size, const std::string& source) {
  return parse_header(data, size, source).info;
}

Tile decode_tile(const uint8_t* data, size_t size, const std::string& source) {
  const Header h = parse_header(data, size, source);
  const size_t available = size - kTileHeaderSize;
  if (h.compressed_size > available) {
    fail(source, "truncated: " + std::to_string(size) + " bytes, the header promises " +
                     std::to_string(kTileHeaderSize + h.compressed_size));
  }
  if (h.compressed_size < available) {
    fail(source, std::to_string(available - h.compressed_size) + " trailing bytes after the tile");
  }
  const uint64_t max_records = std::numeric_limits<uint64_t>::max() / kVoxelRecordSize / 2;
  if (h.voxel_count > max_records || h.cell_count > max_records ||
      h.payload_size != h.voxel_count * kVoxelRecordSize + h.cell_count * kCellRecordSize) {
    fail(source, "inconsistent header: payload of " + std::to_string(h.payload_size) +
                     " bytes does not hold " + std::to_string(h.voxel_count) + " voxels and " +
                     std::to_string(h.cell_count) + " cells");
  }
  const uint8_t* compressed = data + kTileHeaderSize;
  const unsigned long long frame_size = ZSTD_getFrameContentSize(compressed, h.compressed_size);
  if (frame_size == ZSTD_CONTENTSIZE_ERROR || frame_size != h.payload_size) {
    fail(source, "corrupt compressed payload (zstd frame does not match the header)");
  }
  std::vector<uint8_t> payload(h.payload_size);
  const size_t got = ZSTD_decompress(payload.data(), payload.size(), compressed, h.compressed_size);
  if (ZSTD_isError(got)) {
    fail(source, std::string("corrupt compressed payload: ") + ZSTD_getErrorName(got));
  }
  if (got != h.payload_size) {
    fail(source, "corrupt compressed payload: " + std::to_string(got) + " bytes, expected " +
                     std::to_string(h.payload_size));
  }
  mcap::Crc32 crc;
  crc.update(data, kCrcOffset);
  crc.update(payload.data(), payload.size());
  if (crc.value() != h.crc) {
    fail(source, "checksum mismatch: stored " + hex32(h.crc) + ", computed " + hex32(crc.value()));
  }

  Tile tile;
  tile.info = h.info;
  tile.voxels.resize(h.voxel_count);
  tile.cells.resize(h.cell_count);
  ByteReader r(payload.data());
  for (NdtVoxel& v : tile.voxels) {
    v.index.x = r.get<int32_t>();
    v.index.y = r.get<int32_t>();
    v.index.z = r.get<int32_t>();
    v.count = r.get<uint32_t>();
    for (int i = 0; i < 3; ++i) v.mean(i) = r.get<double>();
    v.covariance(0, 0) = r.get<double>();
    v.covariance(0, 1) = v.covariance(1, 0) = r.get<double>();
    v.covariance(0, 2) = v.covariance(2, 0) = r.get<double>();
    v.covariance(1, 1) = r.get<double>();
    v.covariance(1, 2) = v.covariance(2, 1) = r.get<double>();
    v.covariance(2, 2) = r.get<double>();
  }
  for (IntensityCell& c : tile.cells) {
    c.index.x = r.get<uint16_t>();
    c.index.y = r.get<uint16_t>();
    c.count = r.get<uint16_t>();
    c.mean_q = r.get<uint16_t>();
    c.stddev_q = r.get<uint16_t>();
  }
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
