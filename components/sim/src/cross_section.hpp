#pragma once
// The road's cross-section as functions of the road coordinate (s, d): pavement, markings,
// shoulders, median, ditches, terrain and grass. The world rasterizes the heights for ray
// marching and evaluates materials exactly at the hit point. Changes of the test drive are
// applied here, each only inside its stretch.
#include <cstdint>
#include <vector>

#include "milepost/sim/world.hpp"
#include "road.hpp"

namespace milepost::sim {

struct SurfaceSample {
  double ground = 0.0;  // soil / pavement height
  double top = 0.0;     // what a ray meets looking down: pavement or the grass top
  bool paved = false;
};

// Deterministic hashing noise (no global state).
uint64_t hash64(uint64_t a, uint64_t b = 0, uint64_t c = 0);
double hash01(uint64_t a, uint64_t b = 0, uint64_t c = 0);
// Smooth value noise in [-1, 1] with the given cell size.
double value_noise(uint64_t seed, double x, double y, double cell);

class CrossSection {
 public:
  CrossSection(const Scenario& scenario, const RoadLine& road, uint64_t seed,
               std::vector<ChangeSpec> active_changes);

  // (s, d) road coordinate; (x, y) the same point in origin-relative coordinates (terrain noise).
  SurfaceSample surface(double s, double d, double x, double y) const;
  Material material(double s, double d, double x, double y) const;

  // Outer edge of the driving carriageway's pavement at s (d < 0 side, as a positive offset).
  double right_pavement_edge(double s) const;
  double pavement_edge() const { return half_median_ + lanes_ * lane_width_ + shoulder_; }
  double half_median() const { return half_median_; }

 private:
  double widen_at(double s) const;  // extra width of the right carriageway at s
  double mow_at(double s, double d) const;
  double grass_height(double s, double d, double x, double y) const;
  bool dots_to_paint_at(double s) const;
  // Paint material at (s, d) or Asphalt when there is none (marking_hit false).
  bool marking(double s, double d, Material& m) const;
  double terrain(double x, double y) const;

  const Scenario& sc_;
  const RoadLine& road_;
  uint64_t seed_;
  std::vector<ChangeSpec> changes_;
  double half_median_, lane_width_, shoulder_;
  int lanes_;
  bool grass_median_, concrete_, botts_, worn_, urban_;
};

}  // namespace milepost::sim
