#pragma once
// Ray tests against the world's primitive objects (boxes, vertical cylinders, spheres) and the
// uniform xy grid they are binned in, walked along the ray (Amanatides-Woo) so a ray only meets
// the objects of the cells it crosses. Private to the world.
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "milepost/sim/world.hpp"

namespace milepost::sim::world_geometry {

constexpr double kObjectCell = 8.0;

enum class Shape : uint8_t { Box, Cylinder, Sphere };

// Box: center and half extents along (heading, left, up), rotated by yaw. Cylinder: vertical,
// center = (x, y, z0), half = (r, r, height). Sphere: center, half.x() = radius.
struct Object {
  Shape shape = Shape::Box;
  Material material = Material::Metal;
  uint32_t id = 0;
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  Eigen::Vector3d half = Eigen::Vector3d::Ones();
  double cos_yaw = 1.0, sin_yaw = 0.0;
};

inline bool ray_box(const Eigen::Vector3d& o, const Eigen::Vector3d& dir, const Eigen::Vector3d& c, const Eigen::Vector3d& half,
             double cy, double sy, double tmin, double tmax, double& t, Eigen::Vector3d& normal) {
  const Eigen::Vector3d p = o - c;
  const double lo[3] = {cy * p.x() + sy * p.y(), -sy * p.x() + cy * p.y(), p.z()};
  const double ld[3] = {cy * dir.x() + sy * dir.y(), -sy * dir.x() + cy * dir.y(), dir.z()};
  double t0 = tmin, t1 = tmax;
  int axis = -1;
  double sign = 0.0;
  for (int k = 0; k < 3; ++k) {
    if (std::abs(ld[k]) < 1e-12) {
      if (std::abs(lo[k]) > half[k]) return false;
      continue;
    }
    const double inv = 1.0 / ld[k];
    double ta = (-half[k] - lo[k]) * inv, tb = (half[k] - lo[k]) * inv;
    double sg = -1.0;
    if (ta > tb) std::swap(ta, tb), sg = 1.0;
    if (ta > t0) t0 = ta, axis = k, sign = sg;
    t1 = std::min(t1, tb);
    if (t0 > t1) return false;
  }
  if (axis < 0) return false;  // origin inside the box
  t = t0;
  Eigen::Vector3d n_local = Eigen::Vector3d::Zero();
  n_local[axis] = sign;
  normal = Eigen::Vector3d(cy * n_local.x() - sy * n_local.y(), sy * n_local.x() + cy * n_local.y(), n_local.z());
  return true;
}

inline bool ray_cylinder(const Eigen::Vector3d& o, const Eigen::Vector3d& dir, const Object& c, double tmin, double tmax,
                  double& t, Eigen::Vector3d& normal) {
  const double r = c.half.x(), z0 = c.center.z(), z1 = z0 + c.half.z();
  const double px = o.x() - c.center.x(), py = o.y() - c.center.y();
  const double a = dir.x() * dir.x() + dir.y() * dir.y();
  if (a > 1e-12) {
    const double b = px * dir.x() + py * dir.y();
    const double cc = px * px + py * py - r * r;
    const double disc = b * b - a * cc;
    if (disc < 0.0) return false;
    const double tc = (-b - std::sqrt(disc)) / a;
    if (tc > tmin && tc <= tmax) {
      const double z = o.z() + tc * dir.z();
      if (z >= z0 && z <= z1) {
        t = tc;
        normal = Eigen::Vector3d(px + tc * dir.x(), py + tc * dir.y(), 0.0) / r;
        return true;
      }
    }
  }
  if (dir.z() < 0.0 && o.z() > z1) {  // top cap
    const double tt = (z1 - o.z()) / dir.z();
    const double hx = px + tt * dir.x(), hy = py + tt * dir.y();
    if (tt > tmin && tt <= tmax && hx * hx + hy * hy <= r * r) {
      t = tt;
      normal = Eigen::Vector3d::UnitZ();
      return true;
    }
  }
  return false;
}

inline bool ray_sphere(const Eigen::Vector3d& o, const Eigen::Vector3d& dir, const Object& c, double tmin, double tmax,
                double& t, Eigen::Vector3d& normal) {
  const Eigen::Vector3d p = o - c.center;
  const double r = c.half.x();
  const double b = p.dot(dir);
  const double disc = b * b - (p.squaredNorm() - r * r);
  if (disc < 0.0) return false;
  const double tc = -b - std::sqrt(disc);
  if (tc <= tmin || tc > tmax) return false;
  t = tc;
  normal = (p + tc * dir) / r;
  return true;
}

// Objects binned in a uniform xy grid, traversed along the ray (Amanatides-Woo).
class ObjectGrid {
 public:
  void build(const std::vector<Object>& objects) {
    double xmin = 1e300, xmax = -1e300, ymin = 1e300, ymax = -1e300;
    std::vector<Eigen::Vector4d> boxes;
    for (const auto& o : objects) {
      const double r = o.shape == Shape::Box ? std::hypot(o.half.x(), o.half.y()) : o.half.x();
      boxes.emplace_back(o.center.x() - r, o.center.y() - r, o.center.x() + r, o.center.y() + r);
      xmin = std::min(xmin, boxes.back()[0]), ymin = std::min(ymin, boxes.back()[1]);
      xmax = std::max(xmax, boxes.back()[2]), ymax = std::max(ymax, boxes.back()[3]);
      const double top = o.shape == Shape::Box ? o.center.z() + o.half.z()
                         : o.shape == Shape::Cylinder ? o.center.z() + o.half.z() : o.center.z() + o.half.x();
      max_z_ = std::max(max_z_, top);
    }
    if (objects.empty()) return;
    x0_ = xmin, y0_ = ymin;
    nx_ = static_cast<int>((xmax - xmin) / kObjectCell) + 1;
    ny_ = static_cast<int>((ymax - ymin) / kObjectCell) + 1;
    std::vector<std::vector<uint32_t>> cells(static_cast<size_t>(nx_) * ny_);
    for (size_t i = 0; i < objects.size(); ++i) {
      const auto& b = boxes[i];
      for (int cy = cell_y(b[1]); cy <= cell_y(b[3]); ++cy) {
        for (int cx = cell_x(b[0]); cx <= cell_x(b[2]); ++cx) cells[static_cast<size_t>(cy) * nx_ + cx].push_back(static_cast<uint32_t>(i));
      }
    }
    start_.assign(cells.size() + 1, 0);
    for (size_t c = 0; c < cells.size(); ++c) start_[c + 1] = start_[c] + static_cast<uint32_t>(cells[c].size());
    items_.reserve(start_.back());
    for (const auto& c : cells) items_.insert(items_.end(), c.begin(), c.end());
  }

  // Calls visit(object index) for objects in the cells the ray crosses within [t0, t1], in
  // order; visit returns the current best t so the walk stops early.
  template <typename Visit>
  void walk(const Eigen::Vector3d& o, const Eigen::Vector3d& dir, double t0, double t1, Visit&& visit) const {
    if (nx_ == 0) return;
    if (dir.z() >= 0.0 && o.z() + t0 * dir.z() > max_z_) return;
    if (dir.z() > 1e-9) t1 = std::min(t1, (max_z_ - o.z()) / dir.z());
    // Clip the ray to the grid's extent.
    const double ext[2][2] = {{x0_, x0_ + nx_ * kObjectCell}, {y0_, y0_ + ny_ * kObjectCell}};
    for (int k = 0; k < 2; ++k) {
      const double ok = o[k], dk = dir[k];
      if (std::abs(dk) < 1e-12) {
        if (ok < ext[k][0] || ok > ext[k][1]) return;
        continue;
      }
      double ta = (ext[k][0] - ok) / dk, tb = (ext[k][1] - ok) / dk;
      if (ta > tb) std::swap(ta, tb);
      t0 = std::max(t0, ta), t1 = std::min(t1, tb);
    }
    if (t0 > t1) return;
    const double px = o.x() + t0 * dir.x(), py = o.y() + t0 * dir.y();
    int cx = std::clamp(cell_x(px), 0, nx_ - 1), cy = std::clamp(cell_y(py), 0, ny_ - 1);
    const int stx = dir.x() > 0 ? 1 : -1, sty = dir.y() > 0 ? 1 : -1;
    const double inf = std::numeric_limits<double>::infinity();
    auto next_boundary = [&](int c, int st, double origin0, double d, double o_k) {
      if (std::abs(d) < 1e-12) return inf;
      const double b = origin0 + (c + (st > 0 ? 1 : 0)) * kObjectCell;
      return (b - o_k) / d;
    };
    double tmx = next_boundary(cx, stx, x0_, dir.x(), o.x());
    double tmy = next_boundary(cy, sty, y0_, dir.y(), o.y());
    const double dtx = std::abs(dir.x()) < 1e-12 ? inf : kObjectCell / std::abs(dir.x());
    const double dty = std::abs(dir.y()) < 1e-12 ? inf : kObjectCell / std::abs(dir.y());
    while (true) {
      const size_t c = static_cast<size_t>(cy) * nx_ + cx;
      double best = t1;
      for (uint32_t k = start_[c]; k < start_[c + 1]; ++k) best = std::min(best, visit(items_[k]));
      t1 = std::min(t1, best);
      const double t_exit = std::min(tmx, tmy);
      if (t_exit >= t1) return;
      if (tmx < tmy) {
        cx += stx, tmx += dtx;
        if (cx < 0 || cx >= nx_) return;
      } else {
        cy += sty, tmy += dty;
        if (cy < 0 || cy >= ny_) return;
      }
    }
  }

 private:
  int cell_x(double x) const { return std::clamp(static_cast<int>(std::floor((x - x0_) / kObjectCell)), 0, std::max(nx_ - 1, 0)); }
  int cell_y(double y) const { return std::clamp(static_cast<int>(std::floor((y - y0_) / kObjectCell)), 0, std::max(ny_ - 1, 0)); }
  double x0_ = 0, y0_ = 0, max_z_ = -1e30;
  int nx_ = 0, ny_ = 0;
  std::vector<uint32_t> start_, items_;
};

}  // namespace milepost::sim::world_geometry
