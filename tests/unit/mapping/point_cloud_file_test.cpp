// PCD and PLY reading: every encoding gives the same points, optional intensity, non-finite points,
// bounded chunks, and clear errors for truncated or corrupt files.
#include "milepost/mapping/point_cloud_file.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "point_cloud_test_files.hpp"
#include "scratch_dir.hpp"

namespace milepost::mapping {
namespace {

namespace fs = std::filesystem;
using test::CloudPoint;
using test::FieldSpec;

class PointCloudFileTest : public ::testing::Test {
 protected:
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  ::milepost::test::ScratchDir scratch_{"milepost_point_cloud_file_test"};
  const fs::path dir_ = scratch_.path();
};

void expect_points(const PointCloudData& d, const std::vector<CloudPoint>& pts, bool intensity, const std::string& what) {
  ASSERT_EQ(d.size(), pts.size()) << what;
  ASSERT_EQ(d.has_intensity, intensity) << what;
  ASSERT_EQ(d.intensity.size(), intensity ? pts.size() : 0u) << what;
  for (size_t k = 0; k < pts.size(); ++k) {
    ASSERT_EQ(d.x[k], pts[k].x) << what << " point " << k;
    ASSERT_EQ(d.y[k], pts[k].y) << what << " point " << k;
    ASSERT_EQ(d.z[k], pts[k].z) << what << " point " << k;
    if (intensity) {
      ASSERT_EQ(d.intensity[k], pts[k].intensity) << what << " point " << k;
    }
  }
}

std::string error_of(const std::string& path) {
  try {
    read_point_cloud_file(path);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

void truncate_file(const std::string& path, uintmax_t keep) { fs::resize_file(path, keep); }

// Fields in an unusual order with filler fields of several types and counts between them.
const std::vector<FieldSpec> kPcdFields = {{"ring", 'U', 2, 1}, {"z", 'F', 4, 1},  {"_", 'U', 1, 3},
                                           {"x", 'F', 8, 1},    {"t", 'I', 4, 1},  {"intensity", 'U', 1, 1},
                                           {"y", 'F', 4, 1},    {"normal", 'F', 4, 2}};

TEST_F(PointCloudFileTest, EveryEncodingGivesTheSamePoints) {
  const std::vector<CloudPoint> pts = test::make_cloud(1500);
  for (const char* data : {"ascii", "binary", "binary_compressed"}) {
    const std::string p = path(std::string("cloud_") + data + ".pcd");
    test::write_pcd(p, data, kPcdFields, pts);
    const PointCloudHeader h = read_point_cloud_header(p);
    EXPECT_EQ(h.format, PointCloudFormat::Pcd);
    EXPECT_EQ(h.encoding, data);
    EXPECT_EQ(h.points, pts.size());
    EXPECT_EQ(h.intensity_field, "intensity");
    expect_points(read_point_cloud_file(p), pts, true, data);
  }
  const std::vector<FieldSpec> ply_fields = {{"nx", 'F', 4, 1}, {"x", 'F', 4, 1}, {"y", 'F', 8, 1},
                                             {"z", 'F', 4, 1},  {"scalar_intensity", 'U', 2, 1}, {"red", 'U', 1, 1}};
  for (const char* format : {"ascii", "binary_little_endian", "binary_big_endian"}) {
    const std::string p = path(std::string("cloud_") + format + ".ply");
    test::write_ply(p, format, ply_fields, pts);
    const PointCloudHeader h = read_point_cloud_header(p);
    EXPECT_EQ(h.format, PointCloudFormat::Ply);
    EXPECT_EQ(h.intensity_field, "scalar_intensity");
    expect_points(read_point_cloud_file(p), pts, true, format);
  }
}

TEST_F(PointCloudFileTest, IntensityIsReadUnderEachAcceptedName) {
  const std::vector<CloudPoint> pts = test::make_cloud(50);
  for (const char* name : {"i", "reflectivity"}) {
    const std::string p = path(std::string("named_") + name + ".pcd");
    test::write_pcd(p, "binary", {{"x", 'F', 4, 1}, {"y", 'F', 4, 1}, {"z", 'F', 4, 1}, {name, 'F', 4, 1}}, pts);
    expect_points(read_point_cloud_file(p), pts, true, name);
  }
  const std::string p = path("reflectance.ply");
  test::write_ply(p, "binary_little_endian", {{"x", 'F', 4, 1}, {"y", 'F', 4, 1}, {"z", 'F', 4, 1}, {"reflectance", 'F', 4, 1}}, pts);
  expect_points(read_point_cloud_file(p), pts, true, "reflectance");
}

TEST_F(PointCloudFileTest, MissingIntensityIsReportedAsAbsent) {
  const std::vector<CloudPoint> pts = test::make_cloud(200);
  const std::vector<FieldSpec> xyz = {{"x", 'F', 4, 1}, {"y", 'F', 4, 1}, {"z", 'F', 4, 1}, {"rgb", 'F', 4, 1}};
  test::write_pcd(path("xyz.pcd"), "binary_compressed", xyz, pts);
  EXPECT_FALSE(read_point_cloud_header(path("xyz.pcd")).has_intensity);
  expect_points(read_point_cloud_file(path("xyz.pcd")), pts, false, "pcd");
  test::write_ply(path("xyz.ply"), "ascii", xyz, pts);
  expect_points(read_point_cloud_file(path("xyz.ply")), pts, false, "ply");
}

TEST_F(PointCloudFileTest, IntegerCoordinateTypesAreAccepted) {
  std::vector<CloudPoint> pts = test::make_cloud(64);
  for (auto& p : pts) p.x = std::round(p.x), p.y = std::round(p.y), p.z = std::round(p.z);
  const std::string p = path("ints.pcd");
  test::write_pcd(p, "binary", {{"x", 'I', 4, 1}, {"y", 'I', 2, 1}, {"z", 'I', 1, 1}, {"intensity", 'U', 4, 1}}, pts);
  expect_points(read_point_cloud_file(p), pts, true, "ints");
}

TEST_F(PointCloudFileTest, NonFinitePointsAreDroppedAndCounted) {
  std::vector<CloudPoint> pts = test::make_cloud(100);
  pts[3].x = std::numeric_limits<double>::quiet_NaN();
  pts[40].z = std::numeric_limits<double>::infinity();
  pts[77].intensity = std::numeric_limits<float>::quiet_NaN();
  const std::vector<FieldSpec> f = {{"x", 'F', 4, 1}, {"y", 'F', 4, 1}, {"z", 'F', 4, 1}, {"intensity", 'F', 4, 1}};
  std::vector<CloudPoint> kept;
  for (size_t k = 0; k < pts.size(); ++k) {
    if (k != 3 && k != 40 && k != 77) kept.push_back(pts[k]);
  }
  for (const char* data : {"ascii", "binary", "binary_compressed"}) {
    const std::string p = path(std::string("nan_") + data + ".pcd");
    test::write_pcd(p, data, f, pts);
    const PointCloudData d = read_point_cloud_file(p);
    EXPECT_EQ(d.points_dropped, 3u) << data;
    expect_points(d, kept, true, data);
  }
}

TEST_F(PointCloudFileTest, ChunksAreBoundedAndConcatenateToTheWholeFile) {
  const std::vector<CloudPoint> pts = test::make_cloud(1000);
  for (const char* data : {"ascii", "binary", "binary_compressed"}) {
    const std::string p = path(std::string("chunks_") + data + ".pcd");
    test::write_pcd(p, data, kPcdFields, pts);
    const PointCloudData whole = read_point_cloud_file(p);
    PointCloudData joined;
    uint64_t next_first = 0;
    size_t chunks = 0;
    const PointCloudReadStats stats = read_point_cloud(p, 7, [&](const PointChunk& c) {
      EXPECT_LE(c.size(), 7u);
      EXPECT_GT(c.size(), 0u);
      EXPECT_EQ(c.first_point, next_first);
      next_first += 7;
      ++chunks;
      joined.x.insert(joined.x.end(), c.x.begin(), c.x.end());
      joined.y.insert(joined.y.end(), c.y.begin(), c.y.end());
      joined.z.insert(joined.z.end(), c.z.begin(), c.z.end());
      joined.intensity.insert(joined.intensity.end(), c.intensity.begin(), c.intensity.end());
    });
    joined.has_intensity = true;
    EXPECT_EQ(chunks, (1000u + 6u) / 7u) << data;
    EXPECT_EQ(stats.points_read, 1000u);
    expect_points(joined, pts, true, data);
    EXPECT_EQ(joined.x, whole.x);
  }
}

TEST_F(PointCloudFileTest, TruncatedDataNamesThePointWhereItEnds) {
  const std::vector<CloudPoint> pts = test::make_cloud(100);
  const std::vector<FieldSpec> f = {{"x", 'F', 4, 1}, {"y", 'F', 4, 1}, {"z", 'F', 4, 1}, {"intensity", 'F', 4, 1}};
  // 16-byte records: cutting 16 * 40 + 5 bytes into the data leaves 40 whole points.
  const std::string bin = path("cut.pcd");
  test::write_pcd(bin, "binary", f, pts);
  const uintmax_t header = fs::file_size(bin) - 16 * 100;
  truncate_file(bin, header + 16 * 40 + 5);
  std::string e = error_of(bin);
  EXPECT_NE(e.find("cut.pcd"), std::string::npos) << e;
  EXPECT_NE(e.find("truncated data at point 40"), std::string::npos) << e;

  const std::string ply = path("cut.ply");
  test::write_ply(ply, "binary_big_endian", f, pts);
  truncate_file(ply, fs::file_size(ply) - 13 - 16 * 60 - 3);  // face (13 bytes), 60 points and a bit
  e = error_of(ply);
  EXPECT_NE(e.find("truncated data at point 39"), std::string::npos) << e;

  const std::string asc = path("cut_ascii.pcd");
  test::write_pcd(asc, "ascii", f, test::make_cloud(10));
  std::string text;
  {
    std::ifstream in(asc);
    text.assign(std::istreambuf_iterator<char>(in), {});
  }
  // Keep the header and 6 data lines.
  size_t pos = text.find("DATA ascii\n") + 11;
  for (int i = 0; i < 6; ++i) pos = text.find('\n', pos) + 1;
  {
    std::ofstream out(asc, std::ios::trunc);
    out << text.substr(0, pos);
  }
  e = error_of(asc);
  EXPECT_NE(e.find("truncated data at point 6"), std::string::npos) << e;

  const std::string cmp = path("cut_compressed.pcd");
  test::write_pcd(cmp, "binary_compressed", f, pts);
  truncate_file(cmp, fs::file_size(cmp) - 10);
  e = error_of(cmp);
  EXPECT_NE(e.find("truncated data"), std::string::npos) << e;
}

void write_text(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

TEST_F(PointCloudFileTest, CorruptHeadersNameTheLineAndTheProblem) {
  const std::string base =
      "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA ascii\n1 2 3\n";
  struct Case {
    std::string from, to, expect;
  };
  const std::vector<Case> cases = {
      {"TYPE F F F", "TYPE F F Q", "bad header line 5: unsupported TYPE Q with SIZE 4 for field 'z'"},
      {"SIZE 4 4 4", "SIZE 4 4 2", "bad header line 5: unsupported TYPE F with SIZE 2 for field 'z'"},
      {"SIZE 4 4 4", "SIZE 4 4", "bad header line 4: SIZE has 2 values for 3 fields"},
      {"WIDTH 1", "WIDTH one", "bad header line 7: WIDTH 'one' is not a non-negative integer"},
      {"FIELDS x y z", "FIELDS x y w", "no 'z' field"},
      {"DATA ascii", "DATA zip", "bad header line 10: unsupported DATA 'zip'"},
      {"VERSION 0.7", "VERSION 0.7\nBOGUS 1", "bad header line 3: unknown keyword 'BOGUS'"},
      {"POINTS 1", "POINTS 2", "POINTS 2 is not WIDTH x HEIGHT"},
      {"1 2 3\n", "1 2 three\n", "point 0 (line 11): 'three' is not a number"},
      {"1 2 3\n", "1 2\n", "point 0 (line 11): 2 values, expected 3"},
  };
  for (const auto& c : cases) {
    std::string text = base;
    text.replace(text.find(c.from), c.from.size(), c.to);
    const std::string p = path("bad.pcd");
    write_text(p, text);
    const std::string e = error_of(p);
    EXPECT_NE(e.find(c.expect), std::string::npos) << "expected '" << c.expect << "' in: " << e;
    EXPECT_EQ(e.rfind(p, 0), 0u) << e;
  }
  write_text(path("bad.ply"), "ply\nformat ascii 1.0\nelement face 1\nproperty list uchar int v\nend_header\n");
  EXPECT_NE(error_of(path("bad.ply")).find("bad header line 3: element 'face' before 'vertex'"), std::string::npos);
  write_text(path("bad2.ply"), "ply\nformat binary_little_endian 1.0\nelement vertex 1\nproperty float x\n"
                               "property float y\nproperty half z\nend_header\n");
  EXPECT_NE(error_of(path("bad2.ply")).find("bad header line 6: unsupported property type 'half'"), std::string::npos);
  write_text(path("empty.pcd"), "");
  EXPECT_NE(error_of(path("empty.pcd")).find("empty file"), std::string::npos);
  EXPECT_NE(error_of(path("absent.pcd")).find("absent.pcd: cannot open"), std::string::npos);
}

TEST_F(PointCloudFileTest, CorruptCompressedBlockIsReported) {
  const std::vector<CloudPoint> pts = test::make_cloud(300);
  const std::string p = path("corrupt.pcd");
  test::write_pcd(p, "binary_compressed", kPcdFields, pts);
  std::string text;
  {
    std::ifstream in(p, std::ios::binary);
    text.assign(std::istreambuf_iterator<char>(in), {});
  }
  // The first LZF control byte (right after the two sizes) made a back reference into nothing.
  const size_t block = text.find("DATA binary_compressed\n") + 23 + 8;
  text[block] = static_cast<char>(0xff);
  write_text(p, text);
  const std::string e = error_of(p);
  EXPECT_NE(e.find("corrupt binary_compressed block"), std::string::npos) << e;
}

TEST(LzfTest, DecompressesWhatTheTestCompressorWrites) {
  std::mt19937 rng(7);
  std::vector<uint8_t> data;
  for (int i = 0; i < 20000; ++i) data.push_back(static_cast<uint8_t>(i % 1000 < 500 ? rng() % 4 : rng()));
  data.insert(data.end(), 3000, 0x42);  // a long run: overlapping back references
  const std::vector<uint8_t> packed = test::lzf_compress(data);
  EXPECT_LT(packed.size(), data.size());
  EXPECT_EQ(lzf_decompress(packed.data(), packed.size(), data.size()), data);
  EXPECT_THROW(lzf_decompress(packed.data(), packed.size(), data.size() - 1), std::runtime_error);
  EXPECT_THROW(lzf_decompress(packed.data(), packed.size() - 1, data.size()), std::runtime_error);
}

}  // namespace
}  // namespace milepost::mapping
