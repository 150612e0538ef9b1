#include "road.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace milepost::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kStartZ = 180.0;  // m above sea level, central Texas

// One piece of the curvature profile: curvature goes linearly from k0 to k1 over `length`.
struct Piece {
  double s0, length, k0, k1;
};

std::vector<Piece> curvature_profile(const std::vector<std::string>& segments, double total) {
  std::vector<Piece> pieces;
  if (segments.empty()) throw std::invalid_argument("road.segments is empty");
  double s = 0.0, k = 0.0;
  while (s < total) {
    for (const auto& text : segments) {
      std::istringstream in(text);
      std::string kind;
      double length = 0.0, radius = 0.0;
      in >> kind >> length;
      if (kind != "line") in >> radius;
      if (!in || length <= 0.0) throw std::invalid_argument("bad road segment '" + text + "'");
      const double k_end = radius == 0.0 ? 0.0 : 1.0 / radius;
      if (kind == "line") {
        pieces.push_back({s, length, 0.0, 0.0});
        k = 0.0;
      } else if (kind == "arc") {
        pieces.push_back({s, length, k_end, k_end});
        k = k_end;
      } else if (kind == "clothoid") {
        pieces.push_back({s, length, k, k_end});
        k = k_end;
      } else {
        throw std::invalid_argument("bad road segment kind '" + kind + "' in '" + text + "'");
      }
      s += length;
    }
  }
  return pieces;
}

}  // namespace

std::vector<Eigen::Vector2d> read_kitti_path(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open the trajectory file " + path);
  std::vector<Eigen::Vector2d> points;
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    std::istringstream row(line);
    double m[12];
    for (double& v : m) row >> v;
    if (!row) {
      throw std::runtime_error(path + ":" + std::to_string(line_no) + ": a KITTI pose line needs 12 numbers");
    }
    // Camera frame: z forward, x right -> ground plane: forward, left.
    points.emplace_back(m[11], -m[3]);
  }
  if (points.size() < 2) throw std::runtime_error(path + ": a trajectory needs at least 2 poses");
  return points;
}

std::vector<double> path_curvature(const std::vector<Eigen::Vector2d>& points, double step) {
  // Resample by arc length, smooth the heading over +-5 m, differentiate.
  std::vector<Eigen::Vector2d> even{points.front()};
  double carry = 0.0;
  for (size_t i = 1; i < points.size(); ++i) {
    Eigen::Vector2d a = points[i - 1];
    const Eigen::Vector2d b = points[i];
    double seg = (b - a).norm();
    while (carry + seg >= step) {
      const double t = (step - carry) / seg;
      a = a + t * (b - a);
      even.push_back(a);
      seg = (b - a).norm();
      carry = 0.0;
    }
    carry += seg;
  }
  const size_t n = even.size();
  if (n < 12) throw std::runtime_error("a trajectory must be at least 12 m long");
  const size_t w = static_cast<size_t>(std::max(1.0, 5.0 / step));
  std::vector<double> heading(n);
  for (size_t i = 0; i < n; ++i) {
    const size_t a = i > w ? i - w : 0, b = std::min(n - 1, i + w);
    const Eigen::Vector2d d = even[b] - even[a];
    heading[i] = std::atan2(d.y(), d.x());
    if (i > 0) heading[i] = heading[i - 1] + std::remainder(heading[i] - heading[i - 1], 2.0 * kPi);
  }
  std::vector<double> k(n, 0.0);
  for (size_t i = 0; i < n; ++i) {
    const size_t a = i > w ? i - w : 0, b = std::min(n - 1, i + w);
    k[i] = (heading[b] - heading[a]) / (static_cast<double>(b - a) * step);
  }
  return k;
}

namespace {

std::vector<Piece> trajectory_profile(const std::string& file) {
  constexpr double kResample = 1.0;
  const std::vector<double> k = path_curvature(read_kitti_path(file), kResample);
  std::vector<Piece> pieces;
  for (size_t i = 0; i + 1 < k.size(); ++i) {
    pieces.push_back({static_cast<double>(i) * kResample, kResample, k[i], k[i + 1]});
  }
  // Straight beyond the end of the trajectory.
  pieces.push_back({static_cast<double>(k.size() - 1) * kResample, 1e9, 0.0, 0.0});
  return pieces;
}

double profile_curvature(const std::vector<Piece>& pieces, double s) {
  if (s < 0.0) return 0.0;
  auto it = std::upper_bound(pieces.begin(), pieces.end(), s,
                             [](double v, const Piece& p) { return v < p.s0; });
  const Piece& p = *(it == pieces.begin() ? it : it - 1);
  const double u = std::clamp((s - p.s0) / p.length, 0.0, 1.0);
  return p.k0 + (p.k1 - p.k0) * u;
}

}  // namespace

RoadLine::RoadLine(const RoadSpec& spec, double length_m)
    : spec_(spec), length_(length_m), lanes_(spec.lanes),
      origin_(spec.start_easting, spec.start_northing, kStartZ) {
  const auto pieces = spec.trajectory_file.empty() ? curvature_profile(spec.segments, length_ + kMargin + 1.0)
                                                   : trajectory_profile(spec.trajectory_file);
  const double h0 = spec.start_heading_deg * kPi / 180.0;
  const size_t n = static_cast<size_t>(std::ceil((s_max() - s_min()) / kStep)) + 1;
  samples_.resize(n);
  // Before s = 0 the road is straight, along the start heading.
  size_t i0 = static_cast<size_t>(std::lround(kMargin / kStep));
  for (size_t i = 0; i <= i0; ++i) {
    const double s = s_min() + static_cast<double>(i) * kStep;
    samples_[i] = {s * std::cos(h0), s * std::sin(h0), h0, 0.0, 0.0};
  }
  // Heading integrated from curvature in fine substeps (midpoint rule).
  constexpr int kSub = 10;
  const double ds = kStep / kSub;
  double x = 0.0, y = 0.0, h = h0;
  for (size_t i = i0 + 1; i < n; ++i) {
    const double s_prev = static_cast<double>(i - 1 - i0) * kStep;
    for (int k = 0; k < kSub; ++k) {
      const double sa = s_prev + k * ds;
      const double ka = profile_curvature(pieces, sa);
      const double kb = profile_curvature(pieces, sa + ds);
      const double h_mid = h + 0.25 * (3.0 * ka + kb) * 0.5 * ds;  // heading at sa + ds/2
      x += std::cos(h_mid) * ds;
      y += std::sin(h_mid) * ds;
      h += 0.5 * (ka + kb) * ds;
    }
    samples_[i] = {x, y, h, profile_curvature(pieces, s_prev + kStep), 0.0};
  }
  // Superelevation follows the curvature, run off over +-kRunoff so it never jumps.
  constexpr double kRunoff = 40.0;
  std::vector<double> prefix(n + 1, 0.0);
  for (size_t i = 0; i < n; ++i) {
    prefix[i + 1] = prefix[i] - spec.superelevation * std::clamp(samples_[i].curvature * 2500.0, -1.0, 1.0);
  }
  const auto w = static_cast<size_t>(kRunoff / kStep);
  for (size_t i = 0; i < n; ++i) {
    const size_t a = i > w ? i - w : 0, b = std::min(n, i + w + 1);
    samples_[i].bank = (prefix[b] - prefix[a]) / static_cast<double>(b - a);
    samples_[i].tan_bank = std::tan(samples_[i].bank);
    samples_[i].cos_h = std::cos(samples_[i].heading);
    samples_[i].sin_h = std::sin(samples_[i].heading);
  }
  // Grid index for the initial guess of project().
  double xmin = 1e300, xmax = -1e300, ymin = 1e300, ymax = -1e300;
  for (const auto& p : samples_) {
    xmin = std::min(xmin, p.x), xmax = std::max(xmax, p.x);
    ymin = std::min(ymin, p.y), ymax = std::max(ymax, p.y);
  }
  grid_x0_ = xmin - grid_cell_;
  grid_y0_ = ymin - grid_cell_;
  grid_nx_ = static_cast<int>((xmax - grid_x0_) / grid_cell_) + 2;
  grid_ny_ = static_cast<int>((ymax - grid_y0_) / grid_cell_) + 2;
  grid_.assign(static_cast<size_t>(grid_nx_) * static_cast<size_t>(grid_ny_), {});
  for (size_t i = 0; i < n; i += 4) {
    const int cx = static_cast<int>((samples_[i].x - grid_x0_) / grid_cell_);
    const int cy = static_cast<int>((samples_[i].y - grid_y0_) / grid_cell_);
    grid_[static_cast<size_t>(cy) * grid_nx_ + cx].push_back(static_cast<uint32_t>(i));
  }
}

void RoadLine::sample_at(double s, double& x, double& y, double& heading, double& curvature) const {
  double c, sn;
  sample_at(s, x, y, heading, curvature, c, sn);
}

void RoadLine::sample_at(double s, double& x, double& y, double& heading, double& curvature, double& c,
                         double& sn) const {
  const double u = (std::clamp(s, s_min(), s_max()) - s_min()) / kStep;
  size_t i = static_cast<size_t>(u);
  if (i + 1 >= samples_.size()) i = samples_.size() - 2;
  const double f = u - static_cast<double>(i);
  const Sample& a = samples_[i];
  const Sample& b = samples_[i + 1];
  // Beyond the sampled range the line continues straight along its end heading.
  const double extra = s < s_min() ? s - s_min() : (s > s_max() ? s - s_max() : 0.0);
  const double dh = (b.heading - a.heading) * f;  // at most a few mrad: series to 1e-12
  heading = a.heading + dh;
  const double cd = 1.0 - 0.5 * dh * dh, sd = dh - dh * dh * dh / 6.0;
  c = a.cos_h * cd - a.sin_h * sd;
  sn = a.sin_h * cd + a.cos_h * sd;
  x = a.x + (b.x - a.x) * f + extra * c;
  y = a.y + (b.y - a.y) * f + extra * sn;
  curvature = a.curvature + (b.curvature - a.curvature) * f;
}

double RoadLine::curvature(double s) const {
  double x, y, h, k;
  sample_at(s, x, y, h, k);
  return k;
}

double RoadLine::heading(double s) const {
  double x, y, h, k;
  sample_at(s, x, y, h, k);
  return h;
}

double RoadLine::grade(double s) const {
  if (spec_.grade_wavelength_m <= 0.0) return 0.0;
  return spec_.grade_amplitude * std::sin(2.0 * kPi * s / spec_.grade_wavelength_m);
}

double RoadLine::superelevation(double s) const {
  // Banked toward the inside of the curve: a left curve raises the right side.
  const double u = (std::clamp(s, s_min(), s_max()) - s_min()) / kStep;
  size_t i = static_cast<size_t>(u);
  if (i + 1 >= samples_.size()) i = samples_.size() - 2;
  const double f = u - static_cast<double>(i);
  return samples_[i].bank + (samples_[i + 1].bank - samples_[i].bank) * f;
}

Eigen::Vector2d RoadLine::local_point(double s, double d) const {
  double x, y, h, k, c, sn;
  sample_at(s, x, y, h, k, c, sn);
  return {x - d * sn, y + d * c};
}

double RoadLine::z_at(double s, double d) const {
  double z = 0.0;
  if (spec_.grade_wavelength_m > 0.0) {
    const double w = 2.0 * kPi / spec_.grade_wavelength_m;
    z = spec_.grade_amplitude / w * (1.0 - std::cos(w * s));
  }
  const double u = (std::clamp(s, s_min(), s_max()) - s_min()) / kStep;
  size_t i = static_cast<size_t>(u);
  if (i + 1 >= samples_.size()) i = samples_.size() - 2;
  const double f = u - static_cast<double>(i);
  return z + d * (samples_[i].tan_bank + (samples_[i + 1].tan_bank - samples_[i].tan_bank) * f);
}

RoadFrame RoadLine::frame_at(double s, double lateral) const {
  double x, y, h, k;
  sample_at(s, x, y, h, k);
  RoadFrame f;
  const Eigen::Vector2d p = local_point(s, lateral);
  f.position = origin_ + Eigen::Vector3d(p.x(), p.y(), z_at(s, lateral));
  f.heading = std::remainder(h, 2.0 * kPi);
  const double scale = 1.0 - k * lateral;
  f.curvature = std::abs(scale) > 1e-6 ? k / scale : k;
  f.grade = grade(s);
  f.superelevation = superelevation(s);
  return f;
}

double RoadLine::lane_center(int lane) const {
  return -(0.5 * spec_.median_width + (lanes_ - lane - 0.5) * spec_.lane_width);
}

size_t RoadLine::nearest_sample(double x, double y) const {
  const int cx = static_cast<int>(std::floor((x - grid_x0_) / grid_cell_));
  const int cy = static_cast<int>(std::floor((y - grid_y0_) / grid_cell_));
  size_t best = 0;
  double best_d2 = std::numeric_limits<double>::infinity();
  int found_ring = -1;
  for (int r = 0; r <= 12; ++r) {
    for (int iy = cy - r; iy <= cy + r; ++iy) {
      for (int ix = cx - r; ix <= cx + r; ++ix) {
        if (std::max(std::abs(ix - cx), std::abs(iy - cy)) != r) continue;
        if (ix < 0 || iy < 0 || ix >= grid_nx_ || iy >= grid_ny_) continue;
        for (uint32_t i : grid_[static_cast<size_t>(iy) * grid_nx_ + ix]) {
          const double d2 = (samples_[i].x - x) * (samples_[i].x - x) + (samples_[i].y - y) * (samples_[i].y - y);
          if (d2 < best_d2) best_d2 = d2, best = i;
        }
      }
    }
    if (found_ring < 0 && best_d2 < std::numeric_limits<double>::infinity()) found_ring = r;
    if (found_ring >= 0 && r >= found_ring + 1) return best;
  }
  if (found_ring >= 0) return best;
  for (size_t i = 0; i < samples_.size(); i += 4) {  // far from the road: brute force
    const double d2 = (samples_[i].x - x) * (samples_[i].x - x) + (samples_[i].y - y) * (samples_[i].y - y);
    if (d2 < best_d2) best_d2 = d2, best = i;
  }
  return best;
}

RoadCoord RoadLine::project_local(double x, double y, double s_hint) const {
  double s = s_hint, d = 0.0;
  for (int it = 0; it < 12; ++it) {
    double px, py, h, k, c, sn;
    sample_at(s, px, py, h, k, c, sn);
    const double along = (x - px) * c + (y - py) * sn;
    d = -(x - px) * sn + (y - py) * c;
    s += along / std::max(0.2, 1.0 - k * d);
    if (std::abs(along) < 1e-7) break;
  }
  return {s, d};
}

RoadCoord RoadLine::project_local(double x, double y) const {
  const size_t i = nearest_sample(x, y);
  return project_local(x, y, s_min() + static_cast<double>(i) * kStep);
}

RoadCoord RoadLine::project(double x, double y) const {
  return project_local(x - origin_.x(), y - origin_.y());
}

}  // namespace milepost::sim
