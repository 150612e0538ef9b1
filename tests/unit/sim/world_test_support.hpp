#pragma once
// The catalog's scenarios and worlds built from them, for the simulator's tests.
#include <memory>
#include <string>

#include "milepost/sim/scenario.hpp"
#include "milepost/sim/world.hpp"

namespace milepost::sim::testing {

inline const std::string kScenarios = std::string(MILEPOST_SOURCE_DIR) + "/components/sim/scenarios";

inline Scenario catalog(const std::string& name) { return load_scenario(kScenarios + "/" + name + ".yaml"); }

inline std::unique_ptr<World> build(Scenario sc, DriveKind drive, double length = 1000.0, uint64_t seed = 7) {
  sc.traffic.vehicles_per_km = 0.0;  // comparisons between drives look at the static world
  WorldOptions o;
  o.drive = drive;
  o.seed = seed;
  o.length_m = length;
  return World::build(sc, o);
}

inline Eigen::Vector2d xy(const World& w, double s, double d) { return w.path().frame_at(s, d).position.head<2>(); }

}  // namespace milepost::sim::testing
