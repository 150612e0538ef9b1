#pragma once
// Point-cloud files as the mapping tools meet them: PCD v0.7 (PCL's format, which Autoware ships its
// pointcloud_map.pcd in) and PLY. Both are read as a stream of bounded chunks, so a map cloud of
// several GB never has to fit in memory; the one exception is PCD `binary_compressed`, which PCL
// writes as a single LZF block over the whole cloud: that block (compressed and decompressed) is held
// in memory while it is handed out in chunks.
//
// Accepted:
//   PCD: DATA ascii, binary, binary_compressed; fields in any order; SIZE/TYPE F4 F8, U1 U2 U4 U8,
//        I1 I2 I4 I8; any COUNT (only the first element of a field is used); x y z required (COUNT 1),
//        intensity optional under the names `intensity`, `i` or `reflectivity`; other fields skipped.
//   PLY: ascii, binary_little_endian, binary_big_endian 1.0; `element vertex` must be the first
//        element, with scalar properties x y z and optionally `intensity`, `scalar_intensity` or
//        `reflectance`; elements after vertex (faces, ...) are ignored.
// Every error is a std::runtime_error naming the file and the problem (header line, point index).
#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace milepost::mapping {

enum class PointCloudFormat { Pcd, Ply };

// What a file's header says, before any point is read.
struct PointCloudHeader {
  PointCloudFormat format = PointCloudFormat::Pcd;
  std::string encoding;          // "ascii", "binary", "binary_compressed", "binary_little_endian", ...
  uint64_t points = 0;           // as declared
  bool has_intensity = false;
  std::string intensity_field;   // the field the intensity is read from; empty without one
  std::vector<std::string> fields;  // every field / vertex property, in file order
};

// A run of consecutive points of a file; the points with a NaN or infinite value are already
// removed, so a chunk may hold fewer than the chunk size asked for (never more).
struct PointChunk {
  std::vector<double> x, y, z;
  std::vector<float> intensity;  // one per point when has_intensity, else empty
  bool has_intensity = false;
  uint64_t first_point = 0;      // file index of the first point this chunk covers

  size_t size() const { return x.size(); }
};

struct PointCloudReadStats {
  uint64_t points_read = 0;     // points delivered to the visitor
  uint64_t points_dropped = 0;  // points with a NaN or infinite coordinate or intensity
};

// Parses the header only. Throws std::runtime_error ("FILE: bad header line N: ...").
PointCloudHeader read_point_cloud_header(const std::string& path);

// Streams the file to `visit` in chunks of at most `chunk_points` points (> 0). The chunk passed is
// reused between calls: copy what you keep.
PointCloudReadStats read_point_cloud(const std::string& path, size_t chunk_points,
                                     const std::function<void(const PointChunk&)>& visit);

// A whole file in memory (a single scan, for instance).
struct PointCloudData {
  std::vector<double> x, y, z;
  std::vector<float> intensity;  // one per point when has_intensity, else empty
  bool has_intensity = false;
  uint64_t points_dropped = 0;

  size_t size() const { return x.size(); }
};
PointCloudData read_point_cloud_file(const std::string& path);

// LZF decompression (liblzf's format, as used by PCD binary_compressed). Throws std::runtime_error
// when the stream is malformed or does not decompress to exactly `output_size` bytes.
std::vector<uint8_t> lzf_decompress(const uint8_t* data, size_t size, size_t output_size);

}  // namespace milepost::mapping
