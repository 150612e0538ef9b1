#pragma once
// Writers of small PCD and PLY files for the reader and import tests, independent of the reader:
// every encoding the reader accepts, with an LZF compressor for PCD binary_compressed.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

namespace milepost::mapping::test {

struct CloudPoint {
  double x = 0, y = 0, z = 0;
  float intensity = 0;
};

// A field of a test file: PCD TYPE letter and SIZE (PLY types are derived from them).
struct FieldSpec {
  std::string name;
  char type = 'F';
  int size = 4;
  int count = 1;
};

// Deterministic points whose coordinates are exact in float (so every encoding carries them
// without rounding) and intensities 0..255.
inline std::vector<CloudPoint> make_cloud(size_t n) {
  std::vector<CloudPoint> pts;
  for (size_t k = 0; k < n; ++k) {
    CloudPoint p;
    p.x = -40.0 + 0.03125 * static_cast<double>((k * 37) % 2560);
    p.y = 12.5 + 0.0625 * static_cast<double>((k * 101) % 1280) - 0.5 * static_cast<double>(k % 3);
    p.z = -1.75 + 0.015625 * static_cast<double>((k * 7) % 300);
    p.intensity = static_cast<float>((k * 13) % 256);
    pts.push_back(p);
  }
  return pts;
}

// The value a field carries for point k.
inline double field_value(const FieldSpec& f, const CloudPoint& p, size_t k, int element) {
  if (f.name == "x") return p.x;
  if (f.name == "y") return p.y;
  if (f.name == "z") return p.z;
  if (f.name == "intensity" || f.name == "i" || f.name == "reflectivity" || f.name == "scalar_intensity" ||
      f.name == "reflectance") {
    return p.intensity;
  }
  return static_cast<double>((k * 3 + static_cast<size_t>(element)) % 100);  // filler fields
}

inline void put(std::vector<uint8_t>* out, const FieldSpec& f, double v, bool big_endian) {
  uint8_t b[8] = {};
  auto store = [&](auto x) { std::memcpy(b, &x, sizeof x); };
  if (f.type == 'F' && f.size == 4) store(static_cast<float>(v));
  if (f.type == 'F' && f.size == 8) store(v);
  if (f.type == 'U' && f.size == 1) store(static_cast<uint8_t>(v));
  if (f.type == 'U' && f.size == 2) store(static_cast<uint16_t>(v));
  if (f.type == 'U' && f.size == 4) store(static_cast<uint32_t>(v));
  if (f.type == 'I' && f.size == 1) store(static_cast<int8_t>(v));
  if (f.type == 'I' && f.size == 2) store(static_cast<int16_t>(v));
  if (f.type == 'I' && f.size == 4) store(static_cast<int32_t>(v));
  if (big_endian) {
    for (int i = 0; i < f.size / 2; ++i) std::swap(b[i], b[f.size - 1 - i]);
  }
  out->insert(out->end(), b, b + f.size);
}

inline std::string ascii_value(const FieldSpec& f, double v) {
  char buf[64];
  if (f.type == 'F') {
    // 9 significant digits carry a float exactly, 17 a double.
    if (f.size == 4) {
      std::snprintf(buf, sizeof buf, "%.9g", static_cast<double>(static_cast<float>(v)));
    } else {
      std::snprintf(buf, sizeof buf, "%.17g", v);
    }
  } else {
    std::snprintf(buf, sizeof buf, "%lld", static_cast<long long>(v));
  }
  return buf;
}

// Greedy LZF (liblzf's format): 3-byte hash matches within 8 KiB, literal runs of up to 32 bytes.
inline std::vector<uint8_t> lzf_compress(const std::vector<uint8_t>& in) {
  std::vector<uint8_t> out;
  std::vector<int64_t> table(1 << 14, -1);
  const size_t n = in.size();
  size_t ip = 0, lit = 0;
  auto literals = [&](size_t end) {
    while (lit < end) {
      const size_t len = std::min<size_t>(32, end - lit);
      out.push_back(static_cast<uint8_t>(len - 1));
      out.insert(out.end(), in.begin() + static_cast<std::ptrdiff_t>(lit),
                 in.begin() + static_cast<std::ptrdiff_t>(lit + len));
      lit += len;
    }
  };
  while (ip + 2 < n) {
    const uint32_t h = ((static_cast<uint32_t>(in[ip]) << 16 | static_cast<uint32_t>(in[ip + 1]) << 8 | in[ip + 2]) *
                        2654435761u) >> 18;
    const int64_t ref = table[h];
    table[h] = static_cast<int64_t>(ip);
    if (ref >= 0 && ip - static_cast<size_t>(ref) <= 8192 && std::memcmp(&in[static_cast<size_t>(ref)], &in[ip], 3) == 0) {
      const size_t r = static_cast<size_t>(ref);
      size_t len = 3;
      while (len < 264 && ip + len < n && in[r + len] == in[ip + len]) ++len;
      literals(ip);
      const size_t off = ip - r - 1, l = len - 2;
      if (l < 7) {
        out.push_back(static_cast<uint8_t>(l << 5 | off >> 8));
      } else {
        out.push_back(static_cast<uint8_t>(7 << 5 | off >> 8));
        out.push_back(static_cast<uint8_t>(l - 7));
      }
      out.push_back(static_cast<uint8_t>(off & 0xff));
      ip += len;
      lit = ip;
    } else {
      ++ip;
    }
  }
  literals(n);
  return out;
}

inline void write_pcd(const std::string& path, const std::string& data, const std::vector<FieldSpec>& fields,
                      const std::vector<CloudPoint>& pts) {
  std::ofstream out(path, std::ios::binary);
  out << "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS";
  for (const auto& f : fields) out << " " << f.name;
  out << "\nSIZE";
  for (const auto& f : fields) out << " " << f.size;
  out << "\nTYPE";
  for (const auto& f : fields) out << " " << f.type;
  out << "\nCOUNT";
  for (const auto& f : fields) out << " " << f.count;
  out << "\nWIDTH " << pts.size() << "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " << pts.size() << "\nDATA " << data
      << "\n";
  if (data == "ascii") {
    for (size_t k = 0; k < pts.size(); ++k) {
      bool first = true;
      for (const auto& f : fields) {
        for (int e = 0; e < f.count; ++e) {
          out << (first ? "" : " ") << ascii_value(f, field_value(f, pts[k], k, e));
          first = false;
        }
      }
      out << "\n";
    }
    return;
  }
  std::vector<uint8_t> bytes;
  if (data == "binary") {
    for (size_t k = 0; k < pts.size(); ++k) {
      for (const auto& f : fields) {
        for (int e = 0; e < f.count; ++e) put(&bytes, f, field_value(f, pts[k], k, e), false);
      }
    }
    out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
    return;
  }
  // binary_compressed: field-major, then LZF, behind the two sizes.
  for (const auto& f : fields) {
    for (size_t k = 0; k < pts.size(); ++k) {
      for (int e = 0; e < f.count; ++e) put(&bytes, f, field_value(f, pts[k], k, e), false);
    }
  }
  const std::vector<uint8_t> packed = lzf_compress(bytes);
  const uint32_t sizes[2] = {static_cast<uint32_t>(packed.size()), static_cast<uint32_t>(bytes.size())};
  out.write(reinterpret_cast<const char*>(sizes), sizeof sizes);
  out.write(reinterpret_cast<const char*>(packed.data()), static_cast<std::streamsize>(packed.size()));
}

inline std::string ply_type(const FieldSpec& f) {
  if (f.type == 'F') return f.size == 4 ? "float" : "double";
  if (f.type == 'U') return f.size == 1 ? "uchar" : f.size == 2 ? "ushort" : "uint";
  return f.size == 1 ? "char" : f.size == 2 ? "short" : "int";
}

// A vertex element with `fields` (COUNT 1 each), then a face element the reader must ignore.
inline void write_ply(const std::string& path, const std::string& format, const std::vector<FieldSpec>& fields,
                      const std::vector<CloudPoint>& pts) {
  std::ofstream out(path, std::ios::binary);
  out << "ply\nformat " << format << " 1.0\ncomment written by the milepost tests\nelement vertex " << pts.size()
      << "\n";
  for (const auto& f : fields) out << "property " << ply_type(f) << " " << f.name << "\n";
  out << "element face 1\nproperty list uchar int vertex_indices\nend_header\n";
  if (format == "ascii") {
    for (size_t k = 0; k < pts.size(); ++k) {
      for (size_t j = 0; j < fields.size(); ++j) {
        out << (j ? " " : "") << ascii_value(fields[j], field_value(fields[j], pts[k], k, 0));
      }
      out << "\n";
    }
    out << "3 0 1 2\n";
    return;
  }
  const bool be = format == "binary_big_endian";
  std::vector<uint8_t> bytes;
  for (size_t k = 0; k < pts.size(); ++k) {
    for (const auto& f : fields) put(&bytes, f, field_value(f, pts[k], k, 0), be);
  }
  bytes.push_back(3);
  for (int v = 0; v < 3; ++v) put(&bytes, FieldSpec{"v", 'I', 4, 1}, v, be);
  out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
}

}  // namespace milepost::mapping::test
