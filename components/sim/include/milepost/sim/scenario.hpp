#pragma once
// A scenario: one clip pair of the catalog (components/sim/scenarios/*.yaml). It says what the
// road and its surroundings look like and what changes between the mapping drive and the test
// drive, where. Loaded with the project's config loader (unknown keys and bad values exit 2).
#include <string>
#include <vector>

#include "milepost/common/config.hpp"

namespace milepost::sim {

struct RoadSpec {
  // Reference-line geometry, repeated to the clip length: a list of segments, each
  // "line LENGTH", "arc LENGTH RADIUS" (left positive) or "clothoid LENGTH RADIUS_END".
  std::vector<std::string> segments = {"line 600", "clothoid 150 2500", "arc 500 2500", "clothoid 150 0", "line 600"};
  // A KITTI-format pose file (12 numbers per line: the 3x4 camera-to-world matrix, camera x
  // right, y down, z forward). When set, the road follows that trajectory's path instead of
  // `segments` (its curvature, rotated to start_heading_deg, placed at start_easting/northing),
  // so a real route can be replayed as a simulated drive; beyond its end the road goes straight.
  // A relative path is relative to the scenario file.
  std::string trajectory_file;
  int lanes = 2;                  // per direction
  double lane_width = 3.66;
  double shoulder_width = 3.0;
  std::string median = "grass";   // grass, barrier
  double median_width = 12.0;
  std::string surface = "asphalt";  // asphalt, concrete
  std::string markings = "paint";   // paint, botts_dots, worn_paint
  double grade_amplitude = 0.02;    // rolling grade, dz/ds
  double grade_wavelength_m = 1500.0;
  double superelevation = 0.02;     // rad on curves
  double start_easting = 620000.0;
  double start_northing = 3460000.0;
  double start_heading_deg = 15.0;
  static void describe(config::Schema<RoadSpec>& s);
};

struct RoadsideSpec {
  double grass_height = 0.4;       // m above the ground
  double terrain_relief = 3.0;     // m, rolling hills amplitude away from the road
  double ditch_depth = 0.8;
  bool guardrails = false;
  double pole_spacing_m = 0.0;     // 0 = none
  double sign_spacing_m = 800.0;
  double gantry_spacing_m = 0.0;
  double overpass_spacing_m = 0.0;
  double tree_density = 0.002;     // per m^2 beyond the clear zone
  double building_density = 0.0;   // per m of road
  double mile_marker_spacing_m = 1609.344;
  bool urban = false;              // curbs, dense buildings, parked cars, intersections
  static void describe(config::Schema<RoadsideSpec>& s);
};

struct TrafficSpec {
  double vehicles_per_km = 4.0;    // other vehicles in the other lanes
  double truck_share = 0.3;
  static void describe(config::Schema<TrafficSpec>& s);
};

// One change between the drives, over [start_m, end_m] of the road. Positions are metres of s
// from the clip start (not fractions of the length): the catalog places every change between
// 300 m and 900 m so that a 1 km clip contains it, and the world applies it exactly inside the
// stretch (a clip shorter than end_m sees the part that fits). Sides are those of the road's
// reference line: "right" is the ego's own roadside (d < 0), "left" the far side beyond the
// median and the opposite carriageway. widen_road adds lateral_shift_m of new pavement on the
// right (one lane width when 0), tapered over 60 m at both ends; its lanes widen with it.
// Occlusion: "left" puts a truck in lane 1 beside the ego (lane 0), "right" on the right
// shoulder; the catalog's test drives are occluded on both sides or on the side the mapping
// drive was not.
struct ChangeSpec {
  // dots_to_paint, shift_markings, widen_road, mow_grass, occlusion
  std::string kind = "dots_to_paint";
  double start_m = 0.0;
  double end_m = 0.0;
  double lateral_shift_m = 0.0;       // shift_markings, widen_road
  double longitudinal_shift_m = 0.0;  // shift_markings
  double mow_height_m = 0.5;          // mow_grass: grass lowered by this much
  std::string side = "both";          // mow_grass, occlusion: left, right, both
  static void describe(config::Schema<ChangeSpec>& s);
};

struct Scenario {
  std::string name;       // file stem, e.g. "repavement_dots_to_paint_1"
  std::string category;   // urban, highway, repavement, terrain, occlusion
  std::string description;
  double length_m = 3400.0;
  double speed_kph = 110.0;
  RoadSpec road;
  RoadsideSpec roadside;
  TrafficSpec traffic;
  std::vector<ChangeSpec> changes;
  // Occlusion in the mapping drive (the test drive gets the `occlusion` changes).
  std::vector<ChangeSpec> mapping_changes;
  static void describe(config::Schema<Scenario>& s);
};

// Loads and validates a scenario file (ConfigError naming file, line, key).
Scenario load_scenario(const std::string& path);
// The catalog's scenario files, sorted by name.
std::vector<std::string> catalog_files(const std::string& scenarios_dir);

}  // namespace milepost::sim
