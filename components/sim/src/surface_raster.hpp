#pragma once
// The world's surface (road, terrain, grass tops) as a height raster in tiles around the road,
// with per-tile slope bounds and per-tile and per-block maxima for skipping empty space while ray
// marching. Private to the world.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "cross_section.hpp"
#include "road.hpp"

namespace milepost::sim::world_geometry {

constexpr double kCorridor = 100.0;  // m each side of the reference line that the raster covers
constexpr double kCell = 0.5;        // raster node spacing, m
constexpr int kTile = 32;            // cells per tile side
constexpr int kNodes = kTile + 1;
constexpr int kBlock = 4;            // cells per block side (max-height bound for skipping)
constexpr int kBlocks = kTile / kBlock;

// Height raster in tiles, only around the road.
class SurfaceRaster {
 public:
  void build(const RoadLine& road, const CrossSection& cross) {
    double xmin = 1e300, xmax = -1e300, ymin = 1e300, ymax = -1e300;
    for (double s = road.s_min(); s <= road.s_max(); s += 4.0) {
      for (double d : {-kCorridor - 20.0, kCorridor + 20.0, 0.0}) {
        const Eigen::Vector2d p = road.local_point(s, d);
        xmin = std::min(xmin, p.x()), xmax = std::max(xmax, p.x());
        ymin = std::min(ymin, p.y()), ymax = std::max(ymax, p.y());
      }
    }
    const double tile_m = kTile * kCell;
    x0_ = std::floor(xmin / tile_m) * tile_m;
    y0_ = std::floor(ymin / tile_m) * tile_m;
    tiles_x_ = static_cast<int>((xmax - x0_) / tile_m) + 1;
    tiles_y_ = static_cast<int>((ymax - y0_) / tile_m) + 1;
    index_.assign(static_cast<size_t>(tiles_x_) * tiles_y_, -1);
    std::vector<double> tile_hint;
    for (double s = road.s_min(); s <= road.s_max(); s += 4.0) {
      for (double d = -kCorridor; d <= kCorridor; d += 4.0) {
        const Eigen::Vector2d p = road.local_point(s, d);
        const int tx = static_cast<int>((p.x() - x0_) / tile_m), ty = static_cast<int>((p.y() - y0_) / tile_m);
        int32_t& idx = index_[static_cast<size_t>(ty) * tiles_x_ + tx];
        if (idx < 0) {
          idx = static_cast<int32_t>(tile_hint.size());
          tile_hint.push_back(s);
        }
      }
    }
    const size_t n_tiles = tile_hint.size();
    height_.assign(n_tiles * kNodes * kNodes, 0.0f);
    s_.assign(n_tiles * kNodes * kNodes, 0.0f);
    max_slope_.assign(n_tiles, 0.0f);
    tile_max_.assign(n_tiles, -1e30f);
    block_max_.assign(n_tiles * kBlocks * kBlocks, -1e30f);
    max_height_ = -1e30;
    for (int ty = 0; ty < tiles_y_; ++ty) {
      for (int tx = 0; tx < tiles_x_; ++tx) {
        const int32_t idx = index_[static_cast<size_t>(ty) * tiles_x_ + tx];
        if (idx < 0) continue;
        const size_t base = static_cast<size_t>(idx) * kNodes * kNodes;
        double hint = tile_hint[static_cast<size_t>(idx)];
        const double cx = x0_ + (tx + 0.5) * tile_m, cy = y0_ + (ty + 0.5) * tile_m;
        hint = road.project_local(cx, cy, hint).s;
        for (int j = 0; j < kNodes; ++j) {
          double row_hint = hint;
          for (int i = 0; i < kNodes; ++i) {
            const double x = x0_ + (tx * kTile + i) * kCell, y = y0_ + (ty * kTile + j) * kCell;
            const RoadCoord rc = road.project_local(x, y, row_hint);
            row_hint = rc.s;
            if (i == 0) hint = rc.s;
            const double h = cross.surface(rc.s, rc.d, x, y).top;
            height_[base + static_cast<size_t>(j) * kNodes + i] = static_cast<float>(h);
            s_[base + static_cast<size_t>(j) * kNodes + i] = static_cast<float>(rc.s);
            max_height_ = std::max(max_height_, h);
          }
        }
        float slope = 0.0f;
        for (int j = 0; j < kNodes; ++j) {
          for (int i = 0; i < kNodes; ++i) {
            const float h = height_[base + static_cast<size_t>(j) * kNodes + i];
            if (i + 1 < kNodes) slope = std::max(slope, std::abs(height_[base + static_cast<size_t>(j) * kNodes + i + 1] - h));
            if (j + 1 < kNodes) slope = std::max(slope, std::abs(height_[base + static_cast<size_t>(j + 1) * kNodes + i] - h));
          }
        }
        for (int j = 0; j < kNodes; ++j) {
          for (int i = 0; i < kNodes; ++i) {
            const float h = height_[base + static_cast<size_t>(j) * kNodes + i];
            tile_max_[static_cast<size_t>(idx)] = std::max(tile_max_[static_cast<size_t>(idx)], h);
            // A node on a block border bounds both blocks that share it.
            for (int by = std::max(0, (j - 1) / kBlock); by <= std::min(kBlocks - 1, j / kBlock); ++by) {
              for (int bx = std::max(0, (i - 1) / kBlock); bx <= std::min(kBlocks - 1, i / kBlock); ++bx) {
                float& m = block_max_[static_cast<size_t>(idx) * kBlocks * kBlocks + static_cast<size_t>(by * kBlocks + bx)];
                m = std::max(m, h);
              }
            }
          }
        }
        // Bound of the bilinear surface's gradient in the tile (both axes at their worst).
        max_slope_[static_cast<size_t>(idx)] = static_cast<float>(1.5 * slope / kCell + 0.01);
      }
    }
  }

  struct Cell {
    size_t base;  // node index of the cell's lower-left corner
    double fx, fy;
    int tile;
    int tx, ty;
    int lx, ly;  // cell within the tile
  };

  bool locate(double x, double y, Cell& c) const {
    const double gx = (x - x0_) / kCell, gy = (y - y0_) / kCell;
    if (!(gx >= 0.0) || !(gy >= 0.0)) return false;
    const auto ix = static_cast<long long>(gx), iy = static_cast<long long>(gy);
    const long long tx = ix / kTile, ty = iy / kTile;
    if (tx >= tiles_x_ || ty >= tiles_y_) return false;
    const int32_t idx = index_[static_cast<size_t>(ty * tiles_x_ + tx)];
    if (idx < 0) return false;
    const long long lx = ix - tx * kTile, ly = iy - ty * kTile;
    c.base = static_cast<size_t>(idx) * kNodes * kNodes + static_cast<size_t>(ly * kNodes + lx);
    c.fx = gx - static_cast<double>(ix);
    c.fy = gy - static_cast<double>(iy);
    c.tile = idx;
    c.tx = static_cast<int>(tx);
    c.ty = static_cast<int>(ty);
    c.lx = static_cast<int>(lx);
    c.ly = static_cast<int>(ly);
    return true;
  }

  double interpolate(const std::vector<float>& v, const Cell& c) const {
    const double a = v[c.base] + (v[c.base + 1] - v[c.base]) * c.fx;
    const double b = v[c.base + kNodes] + (v[c.base + kNodes + 1] - v[c.base + kNodes]) * c.fx;
    return a + (b - a) * c.fy;
  }
  double height(const Cell& c) const { return interpolate(height_, c); }
  double s_hint(const Cell& c) const { return interpolate(s_, c); }
  Eigen::Vector2d gradient(const Cell& c) const {
    const size_t b = c.base;
    const double gx = ((height_[b + 1] - height_[b]) * (1.0 - c.fy) + (height_[b + kNodes + 1] - height_[b + kNodes]) * c.fy) / kCell;
    const double gy = ((height_[b + kNodes] - height_[b]) * (1.0 - c.fx) + (height_[b + kNodes + 1] - height_[b + 1]) * c.fx) / kCell;
    return {gx, gy};
  }
  double max_slope(const Cell& c) const { return max_slope_[static_cast<size_t>(c.tile)]; }
  double max_height() const { return max_height_; }
  double tile_max(const Cell& c) const { return tile_max_[static_cast<size_t>(c.tile)]; }
  double block_max(const Cell& c) const {
    return block_max_[static_cast<size_t>(c.tile) * kBlocks * kBlocks +
                      static_cast<size_t>((c.ly / kBlock) * kBlocks + c.lx / kBlock)];
  }
  // Ray parameter at which (x, y) + t * (dx, dy) leaves the cell's tile (or block).
  double tile_exit(const Cell& c, double x, double y, double dx, double dy) const {
    const double tile_m = kTile * kCell;
    return exit_box(x0_ + c.tx * tile_m, y0_ + c.ty * tile_m, tile_m, x, y, dx, dy);
  }
  double block_exit(const Cell& c, double x, double y, double dx, double dy) const {
    const double block_m = kBlock * kCell;
    return exit_box(x0_ + (c.tx * kTile + (c.lx / kBlock) * kBlock) * kCell,
                    y0_ + (c.ty * kTile + (c.ly / kBlock) * kBlock) * kCell, block_m, x, y, dx, dy);
  }

 private:
  static double exit_box(double bx0, double by0, double tile_m, double x, double y, double dx, double dy) {
    double t = 1e30;
    if (dx > 1e-12) t = std::min(t, (bx0 + tile_m - x) / dx);
    if (dx < -1e-12) t = std::min(t, (bx0 - x) / dx);
    if (dy > 1e-12) t = std::min(t, (by0 + tile_m - y) / dy);
    if (dy < -1e-12) t = std::min(t, (by0 - y) / dy);
    return std::max(t, 0.0);
  }

  double x0_ = 0, y0_ = 0;
  int tiles_x_ = 0, tiles_y_ = 0;
  std::vector<int32_t> index_;
  std::vector<float> height_, s_, max_slope_, tile_max_, block_max_;
  double max_height_ = 0.0;
};

}  // namespace milepost::sim::world_geometry
