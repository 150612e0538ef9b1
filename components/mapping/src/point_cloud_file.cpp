#include "milepost/mapping/point_cloud_file.hpp"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace milepost::mapping {

namespace {

enum class Scalar { I8, U8, I16, U16, I32, U32, I64, U64, F32, F64 };

size_t scalar_size(Scalar t) {
  switch (t) {
    case Scalar::I8:
    case Scalar::U8: return 1;
    case Scalar::I16:
    case Scalar::U16: return 2;
    case Scalar::I32:
    case Scalar::U32:
    case Scalar::F32: return 4;
    case Scalar::I64:
    case Scalar::U64:
    case Scalar::F64: return 8;
  }
  return 0;
}

struct Field {
  std::string name;
  Scalar type = Scalar::F32;
  size_t count = 1;
  size_t offset = 0;        // bytes into a binary record
  size_t first_token = 0;   // index of its first value on an ascii line
};

enum class Encoding { Ascii, Binary, BinaryCompressed };

struct Layout {
  PointCloudHeader header;
  std::vector<Field> fields;
  Encoding encoding = Encoding::Ascii;
  bool big_endian = false;
  size_t record_size = 0;   // bytes per point, binary
  size_t tokens = 0;        // values per point, ascii
  int x = -1, y = -1, z = -1, intensity = -1;  // indices into fields
  std::streamoff data_offset = 0;
  uint64_t header_lines = 0;
};

[[noreturn]] void fail(const std::string& path, const std::string& what) {
  throw std::runtime_error(path + ": " + what);
}

[[noreturn]] void bad_line(const std::string& path, uint64_t line, const std::string& what) {
  fail(path, "bad header line " + std::to_string(line) + ": " + what);
}

std::vector<std::string> words(const std::string& line) {
  std::vector<std::string> out;
  std::istringstream in(line);
  std::string w;
  while (in >> w) out.push_back(w);
  return out;
}

bool read_line(std::istream& in, std::string* line) {
  if (!std::getline(in, *line)) return false;
  if (!line->empty() && line->back() == '\r') line->pop_back();
  return true;
}

uint64_t parse_count(const std::string& path, uint64_t line, const std::string& text, const char* what) {
  char* end = nullptr;
  errno = 0;
  const unsigned long long v = std::strtoull(text.c_str(), &end, 10);
  if (text.empty() || text[0] == '-' || *end != '\0' || errno == ERANGE) {
    bad_line(path, line, std::string(what) + " '" + text + "' is not a non-negative integer");
  }
  return v;
}

bool host_is_big_endian() {
  const uint16_t probe = 1;
  uint8_t first = 0;
  std::memcpy(&first, &probe, 1);
  return first == 0;
}

template <typename T>
T load(const uint8_t* p, bool swap) {
  uint8_t b[sizeof(T)];
  std::memcpy(b, p, sizeof(T));
  if (swap) std::reverse(b, b + sizeof(T));
  T v;
  std::memcpy(&v, b, sizeof(T));
  return v;
}

double decode(const uint8_t* p, Scalar t, bool swap) {
  switch (t) {
    case Scalar::I8: return static_cast<double>(static_cast<int8_t>(p[0]));
    case Scalar::U8: return static_cast<double>(p[0]);
    case Scalar::I16: return static_cast<double>(load<int16_t>(p, swap));
    case Scalar::U16: return static_cast<double>(load<uint16_t>(p, swap));
    case Scalar::I32: return static_cast<double>(load<int32_t>(p, swap));
    case Scalar::U32: return static_cast<double>(load<uint32_t>(p, swap));
    case Scalar::I64: return static_cast<double>(load<int64_t>(p, swap));
    case Scalar::U64: return static_cast<double>(load<uint64_t>(p, swap));
    case Scalar::F32: return static_cast<double>(load<float>(p, swap));
    case Scalar::F64: return load<double>(p, swap);
  }
  return 0.0;
}

// The fields' positions in a record and the x, y, z and intensity fields among them.
void finish_layout(const std::string& path, Layout* layout, const std::vector<std::string>& intensity_names) {
  size_t offset = 0, token = 0;
  for (size_t i = 0; i < layout->fields.size(); ++i) {
    Field& f = layout->fields[i];
    f.offset = offset;
    f.first_token = token;
    offset += scalar_size(f.type) * f.count;
    token += f.count;
    layout->header.fields.push_back(f.name);
    const int index = static_cast<int>(i);
    if (f.name == "x" && layout->x < 0) layout->x = index;
    if (f.name == "y" && layout->y < 0) layout->y = index;
    if (f.name == "z" && layout->z < 0) layout->z = index;
  }
  // The first name in the preference list that the file has.
  for (const auto& name : intensity_names) {
    for (size_t i = 0; i < layout->fields.size() && layout->intensity < 0; ++i) {
      if (layout->fields[i].name == name) layout->intensity = static_cast<int>(i);
    }
  }
  layout->record_size = offset;
  layout->tokens = token;
  for (const char* axis : {"x", "y", "z"}) {
    const int idx = axis[0] == 'x' ? layout->x : axis[0] == 'y' ? layout->y : layout->z;
    if (idx < 0) fail(path, std::string("no '") + axis + "' field in the header (x, y and z are required)");
  }
  layout->header.has_intensity = layout->intensity >= 0;
  if (layout->header.has_intensity) layout->header.intensity_field = layout->fields[layout->intensity].name;
}

Scalar pcd_type(const std::string& path, uint64_t line, char type, uint64_t size, const std::string& field) {
  const std::string what = "unsupported TYPE " + std::string(1, type) + " with SIZE " + std::to_string(size) +
                           " for field '" + field + "'";
  switch (type) {
    case 'F':
      if (size == 4) return Scalar::F32;
      if (size == 8) return Scalar::F64;
      break;
    case 'U':
      if (size == 1) return Scalar::U8;
      if (size == 2) return Scalar::U16;
      if (size == 4) return Scalar::U32;
      if (size == 8) return Scalar::U64;
      break;
    case 'I':
      if (size == 1) return Scalar::I8;
      if (size == 2) return Scalar::I16;
      if (size == 4) return Scalar::I32;
      if (size == 8) return Scalar::I64;
      break;
    default: break;
  }
  bad_line(path, line, what);
}

Layout parse_pcd_header(const std::string& path, std::istream& in) {
  Layout layout;
  layout.header.format = PointCloudFormat::Pcd;
  std::vector<std::string> names, sizes, types, counts;
  uint64_t fields_line = 0, sizes_line = 0, types_line = 0, counts_line = 0;
  bool have_width = false, have_height = false, have_points = false;
  uint64_t width = 0, height = 0, points = 0;
  std::string line;
  uint64_t n = 0;
  bool have_data = false;
  while (read_line(in, &line)) {
    ++n;
    const std::vector<std::string> w = words(line);
    if (w.empty() || w[0][0] == '#') continue;
    const std::string& key = w[0];
    const std::vector<std::string> values(w.begin() + 1, w.end());
    if (key == "VERSION") {
      continue;
    } else if (key == "FIELDS" || key == "COLUMNS") {
      names = values;
      fields_line = n;
    } else if (key == "SIZE") {
      sizes = values;
      sizes_line = n;
    } else if (key == "TYPE") {
      types = values;
      types_line = n;
    } else if (key == "COUNT") {
      counts = values;
      counts_line = n;
    } else if (key == "WIDTH" || key == "HEIGHT" || key == "POINTS") {
      if (values.size() != 1) bad_line(path, n, key + " takes one value");
      const uint64_t v = parse_count(path, n, values[0], key.c_str());
      if (key == "WIDTH") width = v, have_width = true;
      if (key == "HEIGHT") height = v, have_height = true;
      if (key == "POINTS") points = v, have_points = true;
    } else if (key == "VIEWPOINT") {
      if (values.size() != 7) bad_line(path, n, "VIEWPOINT takes 7 values");
    } else if (key == "DATA") {
      if (values.size() != 1) bad_line(path, n, "DATA takes one value");
      if (values[0] == "ascii") {
        layout.encoding = Encoding::Ascii;
      } else if (values[0] == "binary") {
        layout.encoding = Encoding::Binary;
      } else if (values[0] == "binary_compressed") {
        layout.encoding = Encoding::BinaryCompressed;
      } else {
        bad_line(path, n, "unsupported DATA '" + values[0] + "' (ascii, binary, binary_compressed)");
      }
      layout.header.encoding = values[0];
      have_data = true;
      break;
    } else {
      bad_line(path, n, "unknown keyword '" + key + "'");
    }
  }
  if (!have_data) fail(path, "not a PCD file: no DATA line in the header (" + std::to_string(n) + " lines read)");
  if (names.empty()) fail(path, "bad header: no FIELDS line");
  if (sizes.size() != names.size()) {
    bad_line(path, sizes_line ? sizes_line : n, "SIZE has " + std::to_string(sizes.size()) + " values for " +
                                                   std::to_string(names.size()) + " fields");
  }
  if (types.size() != names.size()) {
    bad_line(path, types_line ? types_line : n, "TYPE has " + std::to_string(types.size()) + " values for " +
                                                    std::to_string(names.size()) + " fields");
  }
  if (!counts.empty() && counts.size() != names.size()) {
    bad_line(path, counts_line, "COUNT has " + std::to_string(counts.size()) + " values for " +
                                    std::to_string(names.size()) + " fields");
  }
  (void)fields_line;
  for (size_t i = 0; i < names.size(); ++i) {
    Field f;
    f.name = names[i];
    const uint64_t size = parse_count(path, sizes_line, sizes[i], "SIZE");
    if (types[i].size() != 1) bad_line(path, types_line, "TYPE '" + types[i] + "' is not one of F, U, I");
    f.type = pcd_type(path, types_line, types[i][0], size, f.name);
    f.count = counts.empty() ? 1 : parse_count(path, counts_line, counts[i], "COUNT");
    if (f.count == 0) bad_line(path, counts_line, "COUNT of field '" + f.name + "' is 0");
    if ((f.name == "x" || f.name == "y" || f.name == "z") && f.count != 1) {
      bad_line(path, counts_line, "field '" + f.name + "' must have COUNT 1");
    }
    layout.fields.push_back(f);
  }
  if (!have_points && !(have_width && have_height)) fail(path, "bad header: neither POINTS nor WIDTH and HEIGHT");
  if (have_points && have_width && have_height && width * height != points) {
    fail(path, "bad header: POINTS " + std::to_string(points) + " is not WIDTH x HEIGHT = " +
                   std::to_string(width) + " x " + std::to_string(height));
  }
  layout.header.points = have_points ? points : width * height;
  layout.header_lines = n;
  finish_layout(path, &layout, {"intensity", "i", "reflectivity"});
  return layout;
}

Scalar ply_type(const std::string& path, uint64_t line, const std::string& t) {
  if (t == "char" || t == "int8") return Scalar::I8;
  if (t == "uchar" || t == "uint8") return Scalar::U8;
  if (t == "short" || t == "int16") return Scalar::I16;
  if (t == "ushort" || t == "uint16") return Scalar::U16;
  if (t == "int" || t == "int32") return Scalar::I32;
  if (t == "uint" || t == "uint32") return Scalar::U32;
  if (t == "float" || t == "float32") return Scalar::F32;
  if (t == "double" || t == "float64") return Scalar::F64;
  bad_line(path, line, "unsupported property type '" + t + "'");
}

Layout parse_ply_header(const std::string& path, std::istream& in) {
  Layout layout;
  layout.header.format = PointCloudFormat::Ply;
  std::string line;
  uint64_t n = 0;
  read_line(in, &line);
  ++n;
  bool have_format = false, in_vertex = false, seen_vertex = false, have_end = false;
  while (read_line(in, &line)) {
    ++n;
    const std::vector<std::string> w = words(line);
    if (w.empty()) continue;
    const std::string& key = w[0];
    if (key == "comment" || key == "obj_info") continue;
    if (key == "format") {
      if (w.size() != 3) bad_line(path, n, "format takes an encoding and a version");
      if (w[1] == "ascii") {
        layout.encoding = Encoding::Ascii;
      } else if (w[1] == "binary_little_endian" || w[1] == "binary_big_endian") {
        layout.encoding = Encoding::Binary;
        layout.big_endian = w[1] == "binary_big_endian";
      } else {
        bad_line(path, n, "unsupported format '" + w[1] + "'");
      }
      if (w[2] != "1.0") bad_line(path, n, "unsupported PLY version '" + w[2] + "'");
      layout.header.encoding = w[1];
      have_format = true;
    } else if (key == "element") {
      if (w.size() != 3) bad_line(path, n, "element takes a name and a count");
      if (seen_vertex) {
        in_vertex = false;
        continue;
      }
      if (w[1] != "vertex") bad_line(path, n, "element '" + w[1] + "' before 'vertex' is not supported");
      layout.header.points = parse_count(path, n, w[2], "vertex count");
      seen_vertex = in_vertex = true;
    } else if (key == "property") {
      if (!seen_vertex) bad_line(path, n, "property outside an element");
      if (!in_vertex) continue;
      if (w.size() >= 2 && w[1] == "list") bad_line(path, n, "list property in the vertex element is not supported");
      if (w.size() != 3) bad_line(path, n, "property takes a type and a name");
      Field f;
      f.type = ply_type(path, n, w[1]);
      f.name = w[2];
      layout.fields.push_back(f);
    } else if (key == "end_header") {
      have_end = true;
      break;
    } else {
      bad_line(path, n, "unknown keyword '" + key + "'");
    }
  }
  if (!have_end) fail(path, "bad header: no end_header (" + std::to_string(n) + " lines read)");
  if (!have_format) fail(path, "bad header: no format line");
  if (!seen_vertex) fail(path, "bad header: no vertex element");
  layout.header_lines = n;
  finish_layout(path, &layout, {"intensity", "scalar_intensity", "reflectance"});
  return layout;
}

Layout parse_header(const std::string& path, std::ifstream& in) {
  if (!in) fail(path, "cannot open");
  std::string first;
  if (!read_line(in, &first)) fail(path, "empty file");
  const bool ply = first == "ply";
  in.clear();
  in.seekg(0);
  Layout layout = ply ? parse_ply_header(path, in) : parse_pcd_header(path, in);
  layout.data_offset = in.tellg();
  if (layout.data_offset < 0) {
    // The header ended exactly at the end of the file: no data follows.
    in.clear();
    in.seekg(0, std::ios::end);
    layout.data_offset = in.tellg();
  }
  return layout;
}

// Collects points into chunks of at most `chunk_points` file points, dropping non-finite ones.
class ChunkSink {
 public:
  ChunkSink(size_t chunk_points, bool has_intensity, const std::function<void(const PointChunk&)>& visit)
      : chunk_points_(chunk_points), visit_(visit) {
    chunk_.has_intensity = has_intensity;
    reserve();
  }
  void add(uint64_t index, double x, double y, double z, double intensity) {
    if (covered_ == 0) chunk_.first_point = index;
    ++covered_;
    const float i = static_cast<float>(intensity);
    if (std::isfinite(x) && std::isfinite(y) && std::isfinite(z) && std::isfinite(i)) {
      chunk_.x.push_back(x);
      chunk_.y.push_back(y);
      chunk_.z.push_back(z);
      if (chunk_.has_intensity) chunk_.intensity.push_back(i);
      ++stats_.points_read;
    } else {
      ++stats_.points_dropped;
    }
    if (covered_ == chunk_points_) flush();
  }
  void flush() {
    if (!chunk_.x.empty()) visit_(chunk_);
    chunk_.x.clear();
    chunk_.y.clear();
    chunk_.z.clear();
    chunk_.intensity.clear();
    covered_ = 0;
  }
  const PointCloudReadStats& stats() const { return stats_; }

 private:
  void reserve() {
    const size_t n = std::min<size_t>(chunk_points_, 1 << 20);
    chunk_.x.reserve(n);
    chunk_.y.reserve(n);
    chunk_.z.reserve(n);
    if (chunk_.has_intensity) chunk_.intensity.reserve(n);
  }
  size_t chunk_points_;
  const std::function<void(const PointChunk&)>& visit_;
  PointChunk chunk_;
  size_t covered_ = 0;
  PointCloudReadStats stats_;
};

std::string truncated(uint64_t point, uint64_t points) {
  return "truncated data at point " + std::to_string(point) + ": the file ends after " + std::to_string(point) +
         " of " + std::to_string(points) + " points";
}

void read_ascii(const std::string& path, std::ifstream& in, const Layout& l, ChunkSink* sink) {
  const bool has_i = l.intensity >= 0;
  const size_t tx = l.fields[l.x].first_token, ty = l.fields[l.y].first_token, tz = l.fields[l.z].first_token;
  const size_t ti = has_i ? l.fields[l.intensity].first_token : 0;
  std::string line;
  std::vector<const char*> tokens;
  uint64_t file_line = l.header_lines;
  uint64_t k = 0;
  while (k < l.header.points) {
    if (!read_line(in, &line)) fail(path, truncated(k, l.header.points));
    ++file_line;
    tokens.clear();
    // Tokens are NUL-terminated in place, so strtod can stop at each one.
    for (size_t p = 0; p < line.size();) {
      while (p < line.size() && std::isspace(static_cast<unsigned char>(line[p]))) ++p;
      if (p >= line.size()) break;
      tokens.push_back(line.c_str() + p);
      while (p < line.size() && !std::isspace(static_cast<unsigned char>(line[p]))) ++p;
      if (p < line.size()) line[p++] = '\0';
    }
    if (tokens.empty()) continue;  // blank line between points
    if (tokens.size() != l.tokens) {
      fail(path, "point " + std::to_string(k) + " (line " + std::to_string(file_line) + "): " +
                     std::to_string(tokens.size()) + " values, expected " + std::to_string(l.tokens));
    }
    auto value = [&](size_t t) {
      char* end = nullptr;
      const double v = std::strtod(tokens[t], &end);
      if (end == tokens[t] || *end != '\0') {
        fail(path, "point " + std::to_string(k) + " (line " + std::to_string(file_line) + "): '" + tokens[t] +
                       "' is not a number");
      }
      return v;
    };
    sink->add(k, value(tx), value(ty), value(tz), has_i ? value(ti) : 0.0);
    ++k;
  }
}

void read_binary(const std::string& path, std::ifstream& in, const Layout& l, size_t chunk_points, ChunkSink* sink) {
  const bool swap = l.big_endian != host_is_big_endian();
  const bool has_i = l.intensity >= 0;
  const Field& fx = l.fields[l.x];
  const Field& fy = l.fields[l.y];
  const Field& fz = l.fields[l.z];
  const Field* fi = has_i ? &l.fields[l.intensity] : nullptr;
  const size_t block_points = std::max<size_t>(1, std::min<size_t>(chunk_points, (size_t{8} << 20) / std::max<size_t>(l.record_size, 1)));
  std::vector<uint8_t> buffer(block_points * l.record_size);
  uint64_t k = 0;
  while (k < l.header.points) {
    const size_t want = static_cast<size_t>(std::min<uint64_t>(block_points, l.header.points - k));
    in.read(reinterpret_cast<char*>(buffer.data()), static_cast<std::streamsize>(want * l.record_size));
    const size_t got = static_cast<size_t>(in.gcount()) / l.record_size;
    for (size_t j = 0; j < got; ++j, ++k) {
      const uint8_t* r = buffer.data() + j * l.record_size;
      sink->add(k, decode(r + fx.offset, fx.type, swap), decode(r + fy.offset, fy.type, swap),
                decode(r + fz.offset, fz.type, swap), fi ? decode(r + fi->offset, fi->type, swap) : 0.0);
    }
    if (got < want) fail(path, truncated(k, l.header.points));
  }
}

void read_binary_compressed(const std::string& path, std::ifstream& in, const Layout& l, ChunkSink* sink) {
  uint8_t sizes[8];
  in.read(reinterpret_cast<char*>(sizes), 8);
  if (in.gcount() != 8) fail(path, "truncated data: no binary_compressed block header after the header");
  const bool swap = host_is_big_endian();
  const uint32_t compressed = load<uint32_t>(sizes, swap);
  const uint32_t uncompressed = load<uint32_t>(sizes + 4, swap);
  const uint64_t expected = l.header.points * l.record_size;
  if (uncompressed != expected) {
    fail(path, "binary_compressed block decompresses to " + std::to_string(uncompressed) + " bytes, but " +
                   std::to_string(l.header.points) + " points of " + std::to_string(l.record_size) + " bytes need " +
                   std::to_string(expected));
  }
  if (l.header.points == 0) return;
  std::vector<uint8_t> packed(compressed);
  in.read(reinterpret_cast<char*>(packed.data()), static_cast<std::streamsize>(compressed));
  if (static_cast<uint64_t>(in.gcount()) != compressed) {
    fail(path, "truncated data: the binary_compressed block has " + std::to_string(in.gcount()) + " of " +
                   std::to_string(compressed) + " bytes");
  }
  std::vector<uint8_t> data;
  try {
    data = lzf_decompress(packed.data(), packed.size(), uncompressed);
  } catch (const std::exception& e) {
    fail(path, std::string("corrupt binary_compressed block: ") + e.what());
  }
  packed = {};
  // Decompressed, the data is field-major: every point's first field, then every point's second...
  std::vector<size_t> base(l.fields.size());
  size_t offset = 0;
  for (size_t f = 0; f < l.fields.size(); ++f) {
    base[f] = offset;
    offset += static_cast<size_t>(l.header.points) * scalar_size(l.fields[f].type) * l.fields[f].count;
  }
  auto at = [&](int f, uint64_t k) {
    const Field& field = l.fields[f];
    const size_t stride = scalar_size(field.type) * field.count;
    return decode(data.data() + base[f] + static_cast<size_t>(k) * stride, field.type, swap);
  };
  const bool has_i = l.intensity >= 0;
  for (uint64_t k = 0; k < l.header.points; ++k) {
    sink->add(k, at(l.x, k), at(l.y, k), at(l.z, k), has_i ? at(l.intensity, k) : 0.0);
  }
}

}  // namespace

PointCloudHeader read_point_cloud_header(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return parse_header(path, in).header;
}

PointCloudReadStats read_point_cloud(const std::string& path, size_t chunk_points,
                                     const std::function<void(const PointChunk&)>& visit) {
  if (chunk_points == 0) throw std::invalid_argument("read_point_cloud: chunk_points must be > 0");
  std::ifstream in(path, std::ios::binary);
  const Layout layout = parse_header(path, in);
  in.clear();
  in.seekg(layout.data_offset);
  ChunkSink sink(chunk_points, layout.intensity >= 0, visit);
  switch (layout.encoding) {
    case Encoding::Ascii: read_ascii(path, in, layout, &sink); break;
    case Encoding::Binary: read_binary(path, in, layout, chunk_points, &sink); break;
    case Encoding::BinaryCompressed: read_binary_compressed(path, in, layout, &sink); break;
  }
  sink.flush();
  return sink.stats();
}

PointCloudData read_point_cloud_file(const std::string& path) {
  PointCloudData data;
  const PointCloudHeader header = read_point_cloud_header(path);
  data.has_intensity = header.has_intensity;
  const size_t hint = static_cast<size_t>(std::min<uint64_t>(header.points, uint64_t{1} << 20));
  data.x.reserve(hint);
  data.y.reserve(hint);
  data.z.reserve(hint);
  if (data.has_intensity) data.intensity.reserve(hint);
  const PointCloudReadStats stats = read_point_cloud(path, size_t{1} << 16, [&](const PointChunk& c) {
    data.x.insert(data.x.end(), c.x.begin(), c.x.end());
    data.y.insert(data.y.end(), c.y.begin(), c.y.end());
    data.z.insert(data.z.end(), c.z.begin(), c.z.end());
    data.intensity.insert(data.intensity.end(), c.intensity.begin(), c.intensity.end());
  });
  data.points_dropped = stats.points_dropped;
  return data;
}

}  // namespace milepost::mapping
