// The noise functions of the world and the road's cross-section: surface, grass, markings,
// materials, and the changes (widening, mowing, repaint) along it.
#include "cross_section.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace milepost::sim {

// ---------------------------------------------------------------------------------------------
// Noise

uint64_t hash64(uint64_t a, uint64_t b, uint64_t c) {
  uint64_t h = a * 0x9E3779B97F4A7C15ull ^ (b + 0x632BE59BD9B4E019ull) * 0xC2B2AE3D27D4EB4Full ^
               (c + 0x165667B19E3779F9ull) * 0x27D4EB2F165667C5ull;
  h ^= h >> 33;
  h *= 0xFF51AFD7ED558CCDull;
  h ^= h >> 33;
  h *= 0xC4CEB9FE1A85EC53ull;
  h ^= h >> 33;
  return h;
}

double hash01(uint64_t a, uint64_t b, uint64_t c) {
  return static_cast<double>(hash64(a, b, c) >> 11) * (1.0 / 9007199254740992.0);
}

namespace {
uint64_t as_key(long long v) { return static_cast<uint64_t>(v); }
double smooth(double t) { return t * t * (3.0 - 2.0 * t); }
double smoothstep(double a, double b, double x) { return smooth(std::clamp((x - a) / (b - a), 0.0, 1.0)); }
}  // namespace

double value_noise(uint64_t seed, double x, double y, double cell) {
  const double fx = x / cell, fy = y / cell;
  const double ix = std::floor(fx), iy = std::floor(fy);
  const double tx = smooth(fx - ix), ty = smooth(fy - iy);
  const auto X = static_cast<long long>(ix), Y = static_cast<long long>(iy);
  auto v = [&](long long a, long long b) { return 2.0 * hash01(seed, as_key(a), as_key(b)) - 1.0; };
  const double a = v(X, Y) + (v(X + 1, Y) - v(X, Y)) * tx;
  const double b = v(X, Y + 1) + (v(X + 1, Y + 1) - v(X, Y + 1)) * tx;
  return a + (b - a) * ty;
}

// ---------------------------------------------------------------------------------------------
// Cross-section

namespace {
constexpr double kInnerShoulder = 1.2;   // paved, inside the median width
constexpr double kGravelStrip = 0.6;
constexpr double kSidewalk = 3.0;        // urban
constexpr double kCurb = 0.15;
constexpr double kEdgeLineWidth = 0.15;
constexpr double kLaneLineWidth = 0.10;
constexpr double kDash = 3.0, kDashPeriod = 12.0;  // 3 m dash, 9 m gap
constexpr double kDotSpacing = 1.2, kDotRadius = 0.05;
constexpr double kWidenTaper = 60.0;

bool inside(const ChangeSpec& c, double s) { return s >= c.start_m && s <= c.end_m; }
}  // namespace

CrossSection::CrossSection(const Scenario& scenario, const RoadLine& road, uint64_t seed,
                           std::vector<ChangeSpec> active_changes)
    : sc_(scenario), road_(road), seed_(seed), changes_(std::move(active_changes)),
      half_median_(0.5 * scenario.road.median_width), lane_width_(scenario.road.lane_width),
      shoulder_(scenario.road.shoulder_width), lanes_(scenario.road.lanes),
      grass_median_(scenario.road.median == "grass"), concrete_(scenario.road.surface == "concrete"),
      botts_(scenario.road.markings == "botts_dots"), worn_(scenario.road.markings == "worn_paint"),
      urban_(scenario.roadside.urban) {}

double CrossSection::widen_at(double s) const {
  double w = 0.0;
  for (const auto& c : changes_) {
    if (c.kind != "widen_road" || !inside(c, s)) continue;
    const double amount = c.lateral_shift_m != 0.0 ? std::abs(c.lateral_shift_m) : lane_width_;
    const double taper = std::min(kWidenTaper, 0.5 * (c.end_m - c.start_m));
    w += amount * smoothstep(c.start_m, c.start_m + taper, s) * (1.0 - smoothstep(c.end_m - taper, c.end_m, s));
  }
  return w;
}

double CrossSection::mow_at(double s, double d) const {
  double m = 0.0;
  for (const auto& c : changes_) {
    if (c.kind != "mow_grass" || !inside(c, s)) continue;
    if (c.side == "both" || (c.side == "left" && d > 0.0) || (c.side == "right" && d <= 0.0)) m += c.mow_height_m;
  }
  return m;
}

bool CrossSection::dots_to_paint_at(double s) const {
  for (const auto& c : changes_) {
    if (c.kind == "dots_to_paint" && inside(c, s)) return true;
  }
  return false;
}

double CrossSection::right_pavement_edge(double s) const { return pavement_edge() + widen_at(s); }

double CrossSection::terrain(double x, double y) const {
  return sc_.roadside.terrain_relief *
         (0.7 * value_noise(seed_ ^ 0x7e11, x, y, 110.0) + 0.3 * value_noise(seed_ ^ 0x7e12, x, y, 37.0));
}

double CrossSection::grass_height(double s, double d, double x, double y) const {
  if (sc_.roadside.grass_height <= 0.0) return 0.0;
  const double g = sc_.roadside.grass_height * (0.9 + 0.1 * value_noise(seed_ ^ 0x62a5, x, y, 6.0)) - mow_at(s, d);
  return std::max(0.02, g);  // mown to the stubble
}

SurfaceSample CrossSection::surface(double s, double d, double x, double y) const {
  SurfaceSample out;
  const double a = std::abs(d);
  const double sg = d < 0.0 ? -1.0 : 1.0;
  const double inner = grass_median_ ? half_median_ - kInnerShoulder : 0.0;
  const double edge = d < 0.0 ? right_pavement_edge(s) : pavement_edge();
  const double grass_top = grass_height(s, d, x, y);
  if (a < inner) {
    // Depressed grass median draining to its center.
    const double depth = std::min(0.6, 0.08 * inner);
    out.ground = road_.z_at(s, sg * inner) - depth * (1.0 - smooth(a / inner));
    out.top = out.ground + grass_top;
    return out;
  }
  if (a <= edge) {
    out.ground = out.top = road_.z_at(s, d);
    out.paved = true;
    return out;
  }
  const double u = a - edge;
  const double base = road_.z_at(s, sg * edge);
  if (urban_) {
    if (u <= kSidewalk) {
      out.ground = out.top = base + kCurb;
      out.paved = true;
      return out;
    }
    out.ground = base + kCurb + terrain(x, y) * 0.1 * smoothstep(kSidewalk, 40.0, u);
    out.top = out.ground + std::min(grass_top, 0.08);
    return out;
  }
  const double ditch = sc_.roadside.ditch_depth;
  double profile;
  if (u < kGravelStrip) {
    profile = -0.03;
  } else if (u < 6.0) {
    profile = -ditch * (u - kGravelStrip) / (6.0 - kGravelStrip);
  } else if (u < 8.0) {
    profile = -ditch;
  } else {
    profile = -ditch * (1.0 - smoothstep(8.0, 14.0, u));
  }
  out.ground = base + profile + terrain(x, y) * smoothstep(14.0, 60.0, u);
  out.top = out.ground + (u < kGravelStrip ? 0.0 : grass_top);
  return out;
}

bool CrossSection::marking(double s, double d, Material& m) const {
  for (const auto& c : changes_) {
    if (c.kind == "shift_markings" && inside(c, s)) {
      s -= c.longitudinal_shift_m;
      d -= c.lateral_shift_m;
      break;
    }
  }
  const double a = std::abs(d);
  const double extra = d < 0.0 ? widen_at(s) : 0.0;
  const double lane = lane_width_ + extra / lanes_;
  const uint64_t side = d < 0.0 ? 1 : 2;
  for (int k = 0; k <= lanes_; ++k) {
    const double pos = half_median_ + k * lane;
    const bool edge = k == 0 || k == lanes_;
    const double half = 0.5 * (edge ? kEdgeLineWidth : kLaneLineWidth);
    if (std::abs(a - pos) > std::max(half, kDotRadius)) continue;
    const double worn_gap = hash01(seed_ ^ 0x3011, as_key(static_cast<long long>(std::floor(s * 3.0))), side * 16 + static_cast<uint64_t>(k));
    if (edge) {
      if (std::abs(a - pos) > half) continue;
      if (worn_) {
        if (worn_gap < 0.15) continue;
        m = Material::WornPaint;
      } else {
        m = k == 0 ? Material::PaintYellow : Material::PaintWhite;
      }
      return true;
    }
    if (botts_ && !dots_to_paint_at(s)) {
      const double ds = s - std::round(s / kDotSpacing) * kDotSpacing;
      if (ds * ds + (a - pos) * (a - pos) > kDotRadius * kDotRadius) continue;
      m = Material::BottsDot;
      return true;
    }
    if (std::abs(a - pos) > half) continue;
    const double phase = s - std::floor(s / kDashPeriod) * kDashPeriod;
    if (phase >= kDash) continue;
    if (worn_) {
      if (worn_gap < 0.35) continue;
      m = Material::WornPaint;
    } else {
      m = Material::PaintWhite;
    }
    return true;
  }
  return false;
}

Material CrossSection::material(double s, double d, double x, double y) const {
  const double a = std::abs(d);
  const double edge = d < 0.0 ? right_pavement_edge(s) : pavement_edge();
  const double inner = grass_median_ ? half_median_ - kInnerShoulder : 0.0;
  if (urban_ && a > edge && a - edge <= kSidewalk) return Material::Concrete;  // sidewalk
  if (a < inner || a > edge) {
    if (!urban_ && a > edge && a - edge < kGravelStrip) return Material::Gravel;
    return grass_height(s, d, x, y) > 0.015 ? Material::Grass : Material::Soil;
  }
  Material m;
  if (marking(s, d, m)) return m;
  const Material base = concrete_ ? Material::Concrete : Material::Asphalt;
  const Material other = concrete_ ? Material::Asphalt : Material::Concrete;
  if (d < 0.0 && a > pavement_edge()) return other;  // new pavement of a widening
  if (concrete_ && s - std::floor(s / 4.5) * 4.5 < 0.025) return Material::Asphalt;  // sealed joints
  // Patches: a few rectangles per lane and 25 m block.
  const long long block = static_cast<long long>(std::floor(s / 25.0));
  const long long lane = static_cast<long long>(std::floor(d / lane_width_));
  if (hash01(seed_ ^ 0x9a7c, as_key(block), as_key(lane)) < 0.06) {
    const double s0 = block * 25.0 + 2.0 + 12.0 * hash01(seed_ ^ 0x9a7d, as_key(block), as_key(lane));
    const double len = 2.0 + 8.0 * hash01(seed_ ^ 0x9a7e, as_key(block), as_key(lane));
    if (s >= s0 && s <= s0 + len) return other;
  }
  return base;
}

}  // namespace milepost::sim
