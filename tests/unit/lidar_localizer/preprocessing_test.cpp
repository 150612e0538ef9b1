// Preprocessing against plain references: deskew against the per-point motion formula, the
// two-thread deskew-and-crop against the one-thread pair, and the samplers' cell table against an
// ordered map of "the point of least rank per cell".
#include "milepost/lidar_localizer/preprocessing.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <random>
#include <set>
#include <tuple>
#include <vector>

namespace milepost::lidar_localizer {
namespace {

// A sweep in firing order: 32 rings, azimuth steps sharing a time offset, 0.1 s long.
RawScan sweep(size_t columns, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> range(2.0, 80.0), noise(-0.05, 0.05);
  RawScan s;
  for (size_t c = 0; c < columns; ++c) {
    const double az = 2.0 * M_PI * static_cast<double>(c) / static_cast<double>(columns);
    const float dt = static_cast<float>(-0.1 + 0.1 * static_cast<double>(c) / static_cast<double>(columns));
    for (int ring = 0; ring < 32; ++ring) {
      const double el = (-25.0 + 1.3 * ring) * M_PI / 180.0, r = range(rng);
      s.points.push_back(static_cast<float>(r * std::cos(el) * std::cos(az)), static_cast<float>(r * std::cos(el) * std::sin(az)),
                         static_cast<float>(r * std::sin(el) + noise(rng)), static_cast<float>(ring * 3 + c % 7));
      s.time_offset.push_back(dt);
    }
  }
  return s;
}

TEST(Preprocessing, DeskewMovesEachPointByTheMotionAtItsTime) {
  RawScan scan = sweep(200, 1);
  const RawScan before = scan;
  const Eigen::Vector3d v(33.3, 0.4, 0.0), w(0.01, -0.02, 0.15);
  deskew(v, w, &scan);
  EXPECT_TRUE(scan.deskewed);
  double worst = 0.0;
  for (size_t i = 0; i < scan.points.size(); ++i) {
    const double dt = before.time_offset[i];
    const Eigen::Vector3d p(before.points.x[i], before.points.y[i], before.points.z[i]);
    const Eigen::Vector3d expected = Eigen::AngleAxisd(w.norm() * dt, w.normalized()) * p + v * dt;  // Exp(w dt) p + v dt
    worst = std::max(worst, (expected - Eigen::Vector3d(scan.points.x[i], scan.points.y[i], scan.points.z[i])).norm());
  }
  EXPECT_LT(worst, 1e-5) << "m, float rounding of ~80 m coordinates";
  // At 120 km/h the earliest points (0.1 s before the stamp) move 3.3 m back.
  EXPECT_NEAR(scan.points.x[0] - before.points.x[0], -3.33, 0.1);
  const BodyPoints once = scan.points;
  deskew(v, w, &scan);  // a deskewed scan is left alone
  EXPECT_EQ(scan.points.x, once.x);
}

TEST(Preprocessing, CropCountsWhatItDrops) {
  BodyPoints p;
  p.push_back(10.0f, 0.0f, 0.0f, 1.0f);                                       // kept
  p.push_back(1.0f, 0.0f, 0.0f, 1.0f);                                        // nearer than 3 m
  p.push_back(70.0f, 0.0f, 0.0f, 1.0f);                                       // beyond 60 m
  p.push_back(10.0f, 0.0f, 12.0f, 1.0f);                                      // above 10 m
  p.push_back(-8.0f, 0.5f, 1.0f, 1.0f);                                       // on the trailer
  p.push_back(std::numeric_limits<float>::quiet_NaN(), 0.0f, 0.0f, 1.0f);     // not finite
  p.push_back(5.0f, 4.0f, -1.0f, std::numeric_limits<float>::infinity());    // not finite
  PreprocessStats s;
  const BodyPoints kept = crop(p, CropConfig{}, &s);
  EXPECT_EQ(s.input, 7u);
  EXPECT_EQ(s.kept, 1u);
  EXPECT_EQ(s.cropped, 3u);
  EXPECT_EQ(s.ego, 1u);
  EXPECT_EQ(s.non_finite, 2u);
  ASSERT_EQ(kept.size(), 1u);
  EXPECT_EQ(kept.x[0], 10.0f);
}

TEST(Preprocessing, TwoThreadsDeskewAndCropAsOneDoes) {
  RawScan a = sweep(2100, 2);  // 67,200 points, about the default rig's size
  a.points.x[5] = std::numeric_limits<float>::quiet_NaN();
  RawScan b = a;
  const Eigen::Vector3d v(30.0, -0.2, 0.1), w(0.0, 0.01, -0.08);
  deskew(v, w, &a);
  PreprocessStats sa, sb;
  const BodyPoints one = crop(a.points, CropConfig{}, &sa);
  const BodyPoints two = deskew_and_crop(&b, v, w, CropConfig{}, &sb, 2);
  EXPECT_TRUE(b.deskewed);
  EXPECT_EQ(one.x, two.x);
  EXPECT_EQ(one.y, two.y);
  EXPECT_EQ(one.z, two.z);
  EXPECT_EQ(one.intensity, two.intensity);
  EXPECT_EQ(std::tie(sa.input, sa.non_finite, sa.cropped, sa.ego, sa.kept),
            std::tie(sb.input, sb.non_finite, sb.cropped, sb.ego, sb.kept));
  EXPECT_EQ(sb.non_finite, 1u);
}

using CellKey = std::tuple<long, long, long>;
CellKey cell_of(const BodyPoints& p, size_t i, double size, bool use_z) {
  return {static_cast<long>(std::floor(p.x[i] / size)), static_cast<long>(std::floor(p.y[i] / size)),
          use_z ? static_cast<long>(std::floor(p.z[i] / size)) : 0L};
}

// Each cell's point of least sampler_rank, by an ordered map: what the samplers keep before
// drawing at random.
std::set<std::tuple<float, float, float>> least_rank_per_cell(const BodyPoints& p, double size, bool use_z, uint64_t seed) {
  std::map<CellKey, std::pair<uint64_t, size_t>> best;
  for (size_t i = 0; i < p.size(); ++i) {
    const std::pair<uint64_t, size_t> cand{sampler_rank(seed, i), i};
    auto [it, fresh] = best.emplace(cell_of(p, i, size, use_z), cand);
    if (!fresh && cand.first < it->second.first) it->second = cand;
  }
  std::set<std::tuple<float, float, float>> out;
  for (const auto& [key, ri] : best) out.emplace(p.x[ri.second], p.y[ri.second], p.z[ri.second]);
  return out;
}

std::set<std::tuple<float, float, float>> as_set(const BodyPoints& p) {
  std::set<std::tuple<float, float, float>> out;
  for (size_t i = 0; i < p.size(); ++i) out.emplace(p.x[i], p.y[i], p.z[i]);
  return out;
}

TEST(Preprocessing, SamplersKeepOnePointOfEachCellThenDrawASeededSample) {
  const RawScan scan = sweep(1000, 3);
  for (const bool three_d : {true, false}) {
    const double size = three_d ? 1.0 : 0.1;
    auto sample = [&](uint32_t count, uint64_t seed) {
      return three_d ? sample_voxel_grid(scan.points, size, count, seed) : sample_grid_2d(scan.points, size, count, seed);
    };
    const auto reference = least_rank_per_cell(scan.points, size, three_d, 7);
    ASSERT_GT(reference.size(), 3000u);
    // Every cell's point when the count allows them all.
    EXPECT_EQ(as_set(sample(1000000, 7)), reference) << (three_d ? "voxel grid" : "2D grid");
    // A draw of 2000 of them: repeatable in the seed, another seed another draw, spatial order.
    const BodyPoints a = sample(2000, 7), b = sample(2000, 7), c = sample(2000, 8);
    ASSERT_EQ(a.size(), 2000u);
    EXPECT_EQ(a.x, b.x);
    EXPECT_NE(as_set(a), as_set(c));
    for (const auto& t : as_set(a)) EXPECT_TRUE(reference.count(t)) << "a sampled point is its cell's";
    for (size_t i = 1; i < a.size(); ++i) ASSERT_LE(std::floor(a.x[i - 1]), std::floor(a.x[i])) << "1 m strips along x";
  }
}

// More cells than the cell index starts with (2^16 at half load): it grows, and keeps every cell.
TEST(Preprocessing, SamplersKeepEveryCellWhenTheirIndexGrows) {
  const RawScan scan = sweep(5000, 4);
  const auto reference = least_rank_per_cell(scan.points, 0.05, false, 3);
  ASSERT_GT(reference.size(), 140000u);
  EXPECT_EQ(as_set(sample_grid_2d(scan.points, 0.05, 1000000, 3)), reference);
}

// The dense cell index (a scan's box of cells) and the hash table keep the same cells in the same
// order: the same sample, point for point, in both samplers; a box too large for the dense index
// goes to the hash table.
TEST(Preprocessing, DenseAndHashedCellIndexesGiveTheSameSample) {
  const RawScan scan = sweep(2100, 5);
  const BodyPoints kept = crop(scan.points, CropConfig{});  // the localizer's inputs: the crop window
  const BodyPoints band = road_band(kept, 12.0, 0.5);       // and its road band
  for (const bool three_d : {true, false}) {
    const double size = three_d ? 1.0 : 0.1;
    auto sample = [&](uint32_t count, CellIndex index) {
      return three_d ? sample_voxel_grid(kept, size, count, 11, index) : sample_grid_2d(band, size, count, 11, index);
    };
    for (const uint32_t count : {1000000u, 3000u}) {
      const BodyPoints dense = sample(count, CellIndex::Dense), hashed = sample(count, CellIndex::Hashed);
      ASSERT_GT(dense.size(), three_d ? 2000u : 1000u);
      EXPECT_EQ(dense.x, hashed.x) << (three_d ? "voxel grid" : "2D grid") << ", " << count;
      EXPECT_EQ(dense.y, hashed.y);
      EXPECT_EQ(dense.z, hashed.z);
      EXPECT_EQ(dense.intensity, hashed.intensity);
      EXPECT_EQ(sample(count, CellIndex::Auto).x, dense.x);
    }
  }
  // Two points 2 km apart in 1 cm cells: 200,000 x 200,000 cells.
  BodyPoints far;
  far.push_back(-1000.0f, -1000.0f, 0.0f, 1.0f);
  far.push_back(1000.0f, 1000.0f, 0.0f, 2.0f);
  far.push_back(1000.004f, 1000.004f, 0.0f, 3.0f);  // the second's cell
  EXPECT_THROW(sample_grid_2d(far, 0.01, 10, 1, CellIndex::Dense), std::invalid_argument);
  const BodyPoints wide = sample_grid_2d(far, 0.01, 10, 1);
  EXPECT_EQ(wide.size(), 2u);
  EXPECT_EQ(wide.x, sample_grid_2d(far, 0.01, 10, 1, CellIndex::Hashed).x);
}

// A cell's point is any of its points, not the first the sweep put there: that one sits on the
// side where the sweep enters every cell, and a registration to such points turns with the sweep.
TEST(Preprocessing, ACellsPointIsNotTheFirstInFiringOrder) {
  // A round wall 10 m away, swept in firing order: about 50 columns of each ring per voxel.
  BodyPoints p;
  for (int c = 0; c < 3600; ++c) {
    const double az = 2.0 * M_PI * c / 3600.0;
    for (int ring = 0; ring < 16; ++ring) {
      const double el = (-8.0 + ring) * M_PI / 180.0;
      p.push_back(static_cast<float>(10.0 * std::cos(az)), static_cast<float>(10.0 * std::sin(az)),
                  static_cast<float>(10.0 * std::tan(el)), 1.0f);
    }
  }
  std::map<CellKey, std::vector<size_t>> members;  // each voxel's points in firing order
  for (size_t i = 0; i < p.size(); ++i) members[cell_of(p, i, 1.0, true)].push_back(i);
  std::map<std::tuple<float, float, float>, size_t> index_of;
  for (size_t i = 0; i < p.size(); ++i) index_of.emplace(std::make_tuple(p.x[i], p.y[i], p.z[i]), i);
  const BodyPoints all = sample_voxel_grid(p, 1.0, 1000000, 7);
  // Where in its cell's firing order each kept point falls, 0 (first) to 1 (last), over cells of
  // at least 8 points: uniform has mean 0.5; the first point would give 0.
  double sum = 0.0;
  int cells = 0, first = 0;
  for (size_t j = 0; j < all.size(); ++j) {
    const size_t i = index_of.at(std::make_tuple(all.x[j], all.y[j], all.z[j]));
    const std::vector<size_t>& m = members.at(cell_of(p, i, 1.0, true));
    if (m.size() < 8) continue;
    const size_t pos = static_cast<size_t>(std::find(m.begin(), m.end(), i) - m.begin());
    sum += static_cast<double>(pos) / static_cast<double>(m.size() - 1);
    first += pos == 0;
    ++cells;
  }
  ASSERT_GT(cells, 200);
  EXPECT_NEAR(sum / cells, 0.5, 0.05);
  EXPECT_LT(first, cells / 4);
}

}  // namespace
}  // namespace milepost::lidar_localizer
