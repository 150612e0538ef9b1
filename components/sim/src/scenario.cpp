#include "milepost/sim/scenario.hpp"

#include <algorithm>
#include <filesystem>
#include <sstream>

namespace milepost::sim {
namespace {

std::string check_segment(const std::string& text) {
  std::istringstream in(text);
  std::string kind;
  double length = 0.0, radius = 0.0;
  in >> kind >> length;
  if (kind != "line" && kind != "arc" && kind != "clothoid") return "unknown segment kind '" + kind + "'";
  if (!in || length <= 0.0) return "segment '" + text + "' needs a positive length";
  if (kind != "line") {
    in >> radius;
    if (!in) return "segment '" + text + "' needs a radius";
    if (kind == "arc" && std::abs(radius) < 100.0) return "arc radius must be at least 100 m: '" + text + "'";
    if (kind == "clothoid" && radius != 0.0 && std::abs(radius) < 100.0) {
      return "clothoid end radius must be 0 (straight) or at least 100 m: '" + text + "'";
    }
  }
  std::string rest;
  if (in >> rest) return "segment '" + text + "' has extra words";
  return {};
}

}  // namespace

void RoadSpec::describe(config::Schema<RoadSpec>& s) {
  s.field("trajectory_file", &RoadSpec::trajectory_file,
          "KITTI pose file whose path the road follows instead of segments (empty: segments)");
  s.field("segments", &RoadSpec::segments, "reference line: 'line L', 'arc L R', 'clothoid L R_END' (m, left positive)")
      .check(
          [](const std::vector<std::string>& v) -> std::string {
            if (v.empty()) return "needs at least one segment";
            for (const auto& seg : v) {
              std::string err = check_segment(seg);
              if (!err.empty()) return err;
            }
            return {};
          },
          "a non-empty list of 'line L' / 'arc L R' / 'clothoid L R_END'");
  s.field("lanes", &RoadSpec::lanes, "lanes per direction").range(1, 4);
  s.field("lane_width", &RoadSpec::lane_width, "m").range(2.5, 4.5);
  s.field("shoulder_width", &RoadSpec::shoulder_width, "outer shoulder, m").range(0.0, 5.0);
  s.field("median", &RoadSpec::median, "median type").one_of({"grass", "barrier"});
  s.field("median_width", &RoadSpec::median_width, "between the inner lane edges, m").range(1.0, 40.0);
  s.field("surface", &RoadSpec::surface, "pavement").one_of({"asphalt", "concrete"});
  s.field("markings", &RoadSpec::markings, "lane lines").one_of({"paint", "botts_dots", "worn_paint"});
  s.field("grade_amplitude", &RoadSpec::grade_amplitude, "rolling grade, dz/ds").range(0.0, 0.07);
  s.field("grade_wavelength_m", &RoadSpec::grade_wavelength_m, "m (0 = flat)").range(0.0, 20000.0);
  s.field("superelevation", &RoadSpec::superelevation, "bank on curves, rad").range(0.0, 0.1);
  s.field("start_easting", &RoadSpec::start_easting, "UTM 14N, m").range(166000.0, 834000.0);
  s.field("start_northing", &RoadSpec::start_northing, "UTM 14N, m").range(0.0, 9400000.0);
  s.field("start_heading_deg", &RoadSpec::start_heading_deg, "counter-clockwise from east").range(-360.0, 360.0);
}

void RoadsideSpec::describe(config::Schema<RoadsideSpec>& s) {
  s.field("grass_height", &RoadsideSpec::grass_height, "m above the ground").range(0.0, 1.5);
  s.field("terrain_relief", &RoadsideSpec::terrain_relief, "rolling hills amplitude, m").range(0.0, 30.0);
  s.field("ditch_depth", &RoadsideSpec::ditch_depth, "m").range(0.0, 3.0);
  s.field("guardrails", &RoadsideSpec::guardrails, "W-beam guardrails along the outer shoulders");
  s.field("pole_spacing_m", &RoadsideSpec::pole_spacing_m, "light poles, 0 = none").min(0.0);
  s.field("sign_spacing_m", &RoadsideSpec::sign_spacing_m, "roadside signs, 0 = none").min(0.0);
  s.field("gantry_spacing_m", &RoadsideSpec::gantry_spacing_m, "sign gantries, 0 = none").min(0.0);
  s.field("overpass_spacing_m", &RoadsideSpec::overpass_spacing_m, "overpasses, 0 = none").min(0.0);
  s.field("tree_density", &RoadsideSpec::tree_density, "trees and bushes per m^2 beyond the clear zone").range(0.0, 0.05);
  s.field("building_density", &RoadsideSpec::building_density, "buildings per m of road").range(0.0, 0.2);
  s.field("mile_marker_spacing_m", &RoadsideSpec::mile_marker_spacing_m, "0 = none").min(0.0);
  s.field("urban", &RoadsideSpec::urban, "curbs, dense buildings, parked cars, intersections");
}

void TrafficSpec::describe(config::Schema<TrafficSpec>& s) {
  s.field("vehicles_per_km", &TrafficSpec::vehicles_per_km, "other vehicles in the other lanes").range(0.0, 60.0);
  s.field("truck_share", &TrafficSpec::truck_share, "fraction that are trucks").range(0.0, 1.0);
}

void ChangeSpec::describe(config::Schema<ChangeSpec>& s) {
  s.field("kind", &ChangeSpec::kind, "what changes")
      .one_of({"dots_to_paint", "shift_markings", "widen_road", "mow_grass", "occlusion"});
  s.field("start_m", &ChangeSpec::start_m, "stretch start, m of road").min(0.0);
  s.field("end_m", &ChangeSpec::end_m, "stretch end, m of road").min(0.0);
  s.field("lateral_shift_m", &ChangeSpec::lateral_shift_m, "shift_markings / widen_road, m (left positive)").range(-5.0, 8.0);
  s.field("longitudinal_shift_m", &ChangeSpec::longitudinal_shift_m, "shift_markings, m").range(-12.0, 12.0);
  s.field("mow_height_m", &ChangeSpec::mow_height_m, "mow_grass: grass lowered by, m").range(0.0, 1.5);
  s.field("side", &ChangeSpec::side, "mow_grass / occlusion").one_of({"left", "right", "both"});
  s.rule([](const ChangeSpec& c) -> std::string {
    if (c.end_m <= c.start_m) return "end_m must be greater than start_m";
    return {};
  });
}

void Scenario::describe(config::Schema<Scenario>& s) {
  s.field("category", &Scenario::category, "must match the file name's prefix")
      .one_of({"urban", "highway", "repavement", "terrain", "occlusion"});
  s.field("description", &Scenario::description, "one line for people");
  s.field("length_m", &Scenario::length_m, "default clip length, m").range(200.0, 50000.0);
  s.field("speed_kph", &Scenario::speed_kph, "ego target speed").range(10.0, 120.0);
  s.section("road", &Scenario::road, "reference line and cross-section");
  s.section("roadside", &Scenario::roadside, "terrain, grass and objects");
  s.section("traffic", &Scenario::traffic, "other vehicles");
  s.section_list("changes", &Scenario::changes, "applied in the test drive only");
  s.section_list("mapping_changes", &Scenario::mapping_changes, "occlusion in the mapping drive");
  s.rule([](const Scenario& sc) -> std::string {
    for (const auto& c : sc.mapping_changes) {
      if (c.kind != "occlusion") return "mapping_changes may only hold occlusion changes, got '" + c.kind + "'";
    }
    return {};
  });
}

Scenario load_scenario(const std::string& path) {
  Scenario sc = config::load<Scenario>(path);
  const std::filesystem::path p(path);
  sc.name = p.stem().string();
  if (!sc.road.trajectory_file.empty() && std::filesystem::path(sc.road.trajectory_file).is_relative()) {
    sc.road.trajectory_file = (p.parent_path() / sc.road.trajectory_file).string();
  }
  const std::string prefix = sc.category + "_";
  if (sc.name.rfind(prefix, 0) != 0) {
    throw config::ConfigError(path, 0, "category",
                              "'" + sc.category + "' does not match the file name '" + sc.name + "'");
  }
  return sc;
}

std::vector<std::string> catalog_files(const std::string& scenarios_dir) {
  std::vector<std::string> files;
  for (const auto& e : std::filesystem::directory_iterator(scenarios_dir)) {
    if (e.is_regular_file() && e.path().extension() == ".yaml") files.push_back(e.path().string());
  }
  std::sort(files.begin(), files.end());
  return files;
}

}  // namespace milepost::sim
