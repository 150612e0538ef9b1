#include "milepost/sim/world.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "cross_section.hpp"
#include "object_grid.hpp"
#include "road.hpp"
#include "surface_raster.hpp"

// ---------------------------------------------------------------------------------------------
// The world: the surface raster for ray marching, primitive objects in a grid, traffic.

namespace milepost::sim {
namespace {

using namespace world_geometry;
constexpr uint32_t kTrafficIdBase = 1000000;

std::vector<ChangeSpec> active_changes(const Scenario& sc, DriveKind drive) {
  std::vector<ChangeSpec> out;
  if (drive != DriveKind::Test) return out;
  for (const auto& c : sc.changes) {
    if (c.kind != "occlusion") out.push_back(c);
  }
  return out;
}

class SimWorld final : public World {
 public:
  SimWorld(const Scenario& sc, const WorldOptions& opt)
      : scenario_(sc), options_(opt), road_(sc.road, opt.length_m),
        cross_(scenario_, road_, opt.seed, active_changes(sc, opt.drive)) {
    raster_.build(road_, cross_);
    place_objects();
    grid_.build(objects_);
    place_traffic();
  }

  const LanePath& path() const override { return road_; }
  Eigen::Vector3d origin() const override { return road_.origin(); }
  const std::vector<TrafficVehicle>& traffic() const override { return traffic_; }

  double surface_height(double x, double y) const override {
    const double lx = x - road_.origin().x(), ly = y - road_.origin().y();
    SurfaceRaster::Cell c;
    if (raster_.locate(lx, ly, c)) return raster_.height(c) + road_.origin().z();
    const RoadCoord rc = road_.project_local(lx, ly);
    return cross_.surface(rc.s, rc.d, lx, ly).top + road_.origin().z();
  }

  Material surface_material(double x, double y) const override {
    const double lx = x - road_.origin().x(), ly = y - road_.origin().y();
    SurfaceRaster::Cell c;
    const RoadCoord rc = raster_.locate(lx, ly, c) ? road_.project_local(lx, ly, raster_.s_hint(c))
                                                    : road_.project_local(lx, ly);
    return cross_.material(rc.s, rc.d, lx, ly);
  }

  bool raycast(const Eigen::Vector3d& origin_world, const Eigen::Vector3d& dir, double min_range, double max_range,
               double t_seconds, Hit& hit) const override {
    const Eigen::Vector3d o = origin_world - road_.origin();
    double best = max_range;
    bool found = false;
    Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
    Material material = Material::Asphalt;
    uint32_t id = 0;
    bool is_traffic = false;

    double t_ground;
    SurfaceRaster::Cell cell;
    if (march_ground(o, dir, min_range, max_range, t_ground, cell)) {
      best = t_ground;
      found = true;
      const Eigen::Vector2d g = raster_.gradient(cell);
      normal = Eigen::Vector3d(-g.x(), -g.y(), 1.0).normalized();
      const Eigen::Vector3d p = o + t_ground * dir;
      const RoadCoord rc = road_.project_local(p.x(), p.y(), raster_.s_hint(cell));
      material = cross_.material(rc.s, rc.d, p.x(), p.y());
    }
    grid_.walk(o, dir, min_range, best, [&](uint32_t k) {
      const Object& ob = objects_[k];
      double t;
      Eigen::Vector3d n;
      bool h = false;
      switch (ob.shape) {
        case Shape::Box: h = ray_box(o, dir, ob.center, ob.half, ob.cos_yaw, ob.sin_yaw, min_range, best, t, n); break;
        case Shape::Cylinder: h = ray_cylinder(o, dir, ob, min_range, best, t, n); break;
        case Shape::Sphere: h = ray_sphere(o, dir, ob, min_range, best, t, n); break;
      }
      if (h && t < best) {
        best = t, found = true, normal = n, material = ob.material, id = ob.id, is_traffic = false;
      }
      return best;
    });
    if (!traffic_.empty()) {
      const double s_origin = origin_s(o);
      for (size_t i = 0; i < traffic_.size(); ++i) {
        const TrafficVehicle& v = traffic_[i];
        const double sv = v.s0 + v.speed * t_seconds;
        if (sv < v.s_begin || sv > v.s_end || std::abs(sv - s_origin) > best + v.length) continue;
        const Eigen::Vector2d c = road_.local_point(sv, v.lateral);
        const double yaw = road_.heading(sv);
        const double clearance = v.is_truck ? 0.5 : 0.25;
        const Eigen::Vector3d center(c.x(), c.y(), road_.z_at(sv, v.lateral) + 0.5 * (v.height + clearance));
        const Eigen::Vector3d half(0.5 * v.length, 0.5 * v.width, 0.5 * (v.height - clearance));
        double t;
        Eigen::Vector3d n;
        if (ray_box(o, dir, center, half, std::cos(yaw), std::sin(yaw), min_range, best, t, n) && t < best) {
          best = t, found = true, normal = n, material = Material::Vehicle;
          id = kTrafficIdBase + v.id, is_traffic = true;
        }
      }
    }
    if (!found) return false;
    if (normal.dot(dir) > 0.0) normal = -normal;
    hit.range = best;
    hit.point = origin_world + best * dir;
    hit.normal = normal;
    hit.material = material;
    hit.object_id = id;
    hit.is_traffic = is_traffic;
    return true;
  }

 private:
  // Ray marching over the raster: whole tiles and blocks are skipped while the ray stays above
  // their highest node (the bilinear surface never exceeds it), then slope-bounded steps, and
  // the crossing refined by bisection.
  bool march_ground(const Eigen::Vector3d& o, const Eigen::Vector3d& dir, double tmin, double tmax, double& t_hit,
                    SurfaceRaster::Cell& cell) const {
    constexpr double kMinStep = 0.1, kEps = 1e-4;
    const double hxy = std::hypot(dir.x(), dir.y());
    const double descent = std::min(dir.z(), 0.0);
    const double top = raster_.max_height();
    double t = tmin, t_above = tmin;
    SurfaceRaster::Cell c;
    for (int guard = 0; guard < 100000; ++guard) {
      const Eigen::Vector3d p = o + t * dir;
      if (!raster_.locate(p.x(), p.y(), c)) return false;
      const double f = p.z() - raster_.height(c);
      if (f <= 0.0) {
        if (t == tmin) return false;  // starts below the surface
        double lo = t_above, hi = t;
        for (int k = 0; k < 24 && hi - lo > 1e-4; ++k) {
          const double m = 0.5 * (lo + hi);
          const Eigen::Vector3d pm = o + m * dir;
          SurfaceRaster::Cell cm;
          if (raster_.locate(pm.x(), pm.y(), cm) && pm.z() - raster_.height(cm) > 0.0) {
            lo = m;
          } else {
            hi = m;
          }
        }
        t_hit = hi;
        const Eigen::Vector3d ph = o + hi * dir;
        if (!raster_.locate(ph.x(), ph.y(), cell)) cell = c;
        return true;
      }
      t_above = t;
      if (t >= tmax) return false;
      if (dir.z() >= 0.0 && p.z() > top) return false;
      double t_next;
      const double te = std::min(tmax, t + raster_.tile_exit(c, p.x(), p.y(), dir.x(), dir.y()));
      if (p.z() + (te - t) * descent > raster_.tile_max(c)) {
        t_next = te + kEps;
      } else {
        const double be = std::min(tmax, t + raster_.block_exit(c, p.x(), p.y(), dir.x(), dir.y()));
        if (p.z() + (be - t) * descent > raster_.block_max(c)) {
          t_next = be + kEps;
        } else {
          const double denom = raster_.max_slope(c) * hxy - dir.z();
          const double step = denom > 1e-9 ? f / denom : 1e9;
          t_next = t + std::max(kMinStep, std::min(step, be - t + kEps));
        }
      }
      t = std::min(t_next, tmax);
    }
    return false;
  }

  // s of the ray origin, for culling traffic; a per-thread hint keeps it to a Newton step or two.
  double origin_s(const Eigen::Vector3d& o) const {
    thread_local const void* hint_world = nullptr;
    thread_local double hint_s = 0.0;
    RoadCoord rc;
    if (hint_world == this) {
      rc = road_.project_local(o.x(), o.y(), hint_s);
      if (std::abs(rc.d) > 200.0) rc = road_.project_local(o.x(), o.y());
    } else {
      rc = road_.project_local(o.x(), o.y());
    }
    hint_world = this;
    hint_s = rc.s;
    return rc.s;
  }

  // --- objects --------------------------------------------------------------------------------
  uint32_t new_id() { return next_id_++; }
  double ground_at(double s, double d) const {
    const Eigen::Vector2d p = road_.local_point(s, d);
    return cross_.surface(s, d, p.x(), p.y()).ground;
  }
  // A box at road coordinate (s, d), `along` x `across`, from z0 to z1 above `base_z`.
  void add_box(double s, double d, double along, double across, double z0, double z1, Material m, uint32_t id,
               double base_z, double yaw_offset = 0.0) {
    const Eigen::Vector2d p = road_.local_point(s, d);
    const double yaw = road_.heading(s) + yaw_offset;
    Object o;
    o.shape = Shape::Box;
    o.material = m;
    o.id = id;
    o.center = Eigen::Vector3d(p.x(), p.y(), base_z + 0.5 * (z0 + z1));
    o.half = Eigen::Vector3d(0.5 * along, 0.5 * across, 0.5 * (z1 - z0));
    o.cos_yaw = std::cos(yaw), o.sin_yaw = std::sin(yaw);
    objects_.push_back(o);
  }
  void add_box(double s, double d, double along, double across, double z0, double z1, Material m, uint32_t id) {
    add_box(s, d, along, across, z0, z1, m, id, ground_at(s, d));
  }
  void add_cylinder(double s, double d, double r, double height, Material m, uint32_t id) {
    const Eigen::Vector2d p = road_.local_point(s, d);
    Object o;
    o.shape = Shape::Cylinder;
    o.material = m;
    o.id = id;
    o.center = Eigen::Vector3d(p.x(), p.y(), ground_at(s, d) - 0.2);  // set into the ground
    o.half = Eigen::Vector3d(r, r, height + 0.2);
    objects_.push_back(o);
  }
  void add_sphere(double s, double d, double r, double z_above_ground, Material m, uint32_t id) {
    const Eigen::Vector2d p = road_.local_point(s, d);
    Object o;
    o.shape = Shape::Sphere;
    o.material = m;
    o.id = id;
    o.center = Eigen::Vector3d(p.x(), p.y(), ground_at(s, d) + z_above_ground);
    o.half = Eigen::Vector3d(r, r, r);
    objects_.push_back(o);
  }

  void place_objects();
  void place_traffic();

  Scenario scenario_;
  WorldOptions options_;
  RoadLine road_;
  CrossSection cross_;
  SurfaceRaster raster_;
  std::vector<Object> objects_;
  ObjectGrid grid_;
  std::vector<TrafficVehicle> traffic_;
  uint32_t next_id_ = 1;
};

void SimWorld::place_objects() {
  const RoadsideSpec& rs = scenario_.roadside;
  const RoadSpec& rd = scenario_.road;
  std::mt19937_64 rng(hash64(options_.seed, 0x0b1ec75));
  std::uniform_real_distribution<double> U(0.0, 1.0);
  const double s0 = road_.s_min() + 5.0, s1 = road_.s_max() - 5.0;
  const double hm = cross_.half_median();
  const double pe = cross_.pavement_edge();
  const double lanes_edge = hm + rd.lanes * rd.lane_width;

  if (rd.median == "barrier") {
    for (double s = s0; s < s1; s += 8.0) {
      add_box(s + 4.0, 0.0, 8.02, 0.5, -0.1, 0.81, Material::ConcreteBarrier, new_id());
    }
  }
  if (rs.guardrails) {
    for (double sg : {-1.0, 1.0}) {
      const uint32_t id = new_id();
      for (double s = s0; s < s1; s += 4.0) {
        const double d = sg * (pe + 0.6);
        const double base = ground_at(s, d);
        add_box(s + 2.0, d, 4.02, 0.08, 0.45, 0.8, Material::Metal, id, base);
        add_box(s, d + sg * 0.1, 0.15, 0.15, -0.2, 0.7, Material::Metal, id, base);
      }
    }
  }
  if (rs.pole_spacing_m > 0.0) {
    for (double s = s0 + rs.pole_spacing_m * U(rng); s < s1; s += rs.pole_spacing_m) {
      for (double sg : {-1.0, 1.0}) {
        const double d = sg * (pe + 2.5);
        const uint32_t id = new_id();
        add_cylinder(s, d, 0.12, 11.0, Material::Metal, id);
        add_box(s, d - sg * 1.3, 0.25, 2.6, 10.6, 10.85, Material::Metal, id, ground_at(s, d));
      }
    }
  }
  if (rs.sign_spacing_m > 0.0) {
    for (double s = s0 + rs.sign_spacing_m * U(rng); s < s1; s += rs.sign_spacing_m * (0.7 + 0.6 * U(rng))) {
      for (double sg : {-1.0, 1.0}) {
        const double d = sg * (pe + 4.0);
        const double w = 1.8 + 1.8 * U(rng);
        const uint32_t id = new_id();
        add_cylinder(s, d - 0.4 * w, 0.06, 2.3, Material::Metal, id);
        add_cylinder(s, d + 0.4 * w, 0.06, 2.3, Material::Metal, id);
        add_box(s + sg * 0.08, d, 0.06, w, 2.2, 2.2 + 0.5 * w + 0.6, Material::SignFace, id, ground_at(s, d));
      }
    }
  }
  if (rs.gantry_spacing_m > 0.0) {
    for (double s = s0 + rs.gantry_spacing_m * U(rng); s < s1; s += rs.gantry_spacing_m) {
      const uint32_t id = new_id();
      const double d_out = -(pe + 1.5), d_in = rd.median == "barrier" ? -0.6 : -(hm - 0.5);
      const double base = road_.z_at(s, 0.5 * (d_out + d_in));
      add_cylinder(s, d_out, 0.35, 7.6, Material::Metal, id);
      add_cylinder(s, d_in, 0.35, 7.6, Material::Metal, id);
      add_box(s, 0.5 * (d_out + d_in), 1.2, d_in - d_out, 6.6, 7.6, Material::Metal, id, base);
      for (int l = 0; l < rd.lanes; ++l) {
        add_box(s - 0.7, road_.lane_center(l), 0.08, 3.2, 4.6, 6.6, Material::SignFace, id, base);
      }
    }
  }
  if (rs.overpass_spacing_m > 0.0) {
    for (double s = s0 + 0.5 * rs.overpass_spacing_m * (0.5 + U(rng)); s < s1; s += rs.overpass_spacing_m) {
      const uint32_t id = new_id();
      const double base = road_.z_at(s, 0.0);
      const double span = pe + 30.0;
      add_box(s, 0.0, 14.0, 2.0 * span, 5.6, 7.2, Material::Concrete, id, base);
      for (double d : {-(pe + 1.5), pe + 1.5}) add_box(s, d, 1.2, 1.2, -0.5, 5.6, Material::ConcreteBarrier, id, base);
      if (rd.median == "grass") add_box(s, 0.0, 1.2, 1.2, -0.8, 5.6, Material::ConcreteBarrier, id, base);
      // Abutment walls where the crossing road meets the ground.
      for (double d : {-(pe + 14.0), pe + 14.0}) add_box(s, d, 14.0, 1.0, -3.0, 5.6, Material::Concrete, id, base);
    }
  }
  if (rs.mile_marker_spacing_m > 0.0) {
    for (double s = std::ceil(s0 / rs.mile_marker_spacing_m) * rs.mile_marker_spacing_m; s < s1; s += rs.mile_marker_spacing_m) {
      const uint32_t id = new_id();
      const double d = -(pe + 1.2);
      add_cylinder(s, d, 0.04, 1.0, Material::Metal, id);
      add_box(s - 0.05, d, 0.02, 0.3, 0.9, 1.4, Material::SignFace, id, ground_at(s, d));
    }
  }
  // Trees and bushes beyond the clear zone (a few hundred per km at most on typical highways).
  const double clear = rs.urban ? 40.0 : 12.0;
  const double band = std::max(0.0, kCorridor - 10.0 - (pe + clear));
  const auto n_trees = static_cast<size_t>(std::min(60000.0, rs.tree_density * band * 2.0 * (s1 - s0)));
  for (size_t i = 0; i < n_trees; ++i) {
    const double s = s0 + (s1 - s0) * U(rng);
    const double d = (U(rng) < 0.5 ? -1.0 : 1.0) * (pe + clear + band * U(rng));
    // Groves, not a uniform scatter: about half the road runs for hundreds of metres treeless.
    if (!rs.urban && value_noise(hash64(options_.seed, 0x67a0e), s, 0.0, 350.0) < 0.0) continue;
    const uint32_t id = new_id();
    if (U(rng) < 0.4) {
      const double r = 0.5 + 0.8 * U(rng);
      add_sphere(s, d, r, 0.6 * r, Material::Vegetation, id);
    } else {
      const double h = 2.0 + 3.0 * U(rng), r = 1.5 + 2.5 * U(rng);
      add_cylinder(s, d, 0.15 + 0.15 * U(rng), h, Material::Vegetation, id);
      add_sphere(s, d, r, h + 0.7 * r, Material::Vegetation, id);
    }
  }
  // Sparse buildings well off the road.
  const auto n_buildings = static_cast<size_t>(rs.building_density * (s1 - s0));
  for (size_t i = 0; i < n_buildings; ++i) {
    const double s = s0 + (s1 - s0) * U(rng);
    const double across = 8.0 + 17.0 * U(rng);
    const double d = (U(rng) < 0.5 ? -1.0 : 1.0) * (pe + 30.0 + 0.5 * across + 25.0 * U(rng));
    add_box(s, d, 10.0 + 30.0 * U(rng), across, -1.0, 4.0 + 8.0 * U(rng), Material::Building, new_id(),
            ground_at(s, d), 0.3 * (U(rng) - 0.5));
  }
  if (rs.urban) {
    // Street frontage on both sides with cross streets every block; cars parked at the curb.
    for (double sg : {-1.0, 1.0}) {
      double s = s0;
      double next_street = s0 + 60.0 + 100.0 * U(rng);
      while (s < s1) {
        if (s > next_street) {
          s += 18.0;  // intersection
          next_street = s + 90.0 + 80.0 * U(rng);
          continue;
        }
        const double along = 12.0 + 28.0 * U(rng);
        const double across = 10.0 + 15.0 * U(rng);
        const double d = sg * (pe + 3.0 + 1.0 + 4.0 * U(rng) + 0.5 * across);
        add_box(s + 0.5 * along, d, along, across, -1.0, 6.0 + 24.0 * U(rng), Material::Building, new_id(),
                ground_at(s + 0.5 * along, d));
        s += along + 2.0 + 6.0 * U(rng);
      }
      if (rd.shoulder_width >= 2.0) {
        for (double sp = s0; sp < s1; sp += 7.0) {
          if (U(rng) < 0.55) {
            const double d = sg * (lanes_edge + 0.5 * rd.shoulder_width);
            add_box(sp, d, 4.6, 1.85, 0.2, 1.5, Material::Vehicle, new_id(), road_.z_at(sp, d));
          }
        }
      }
    }
  }
}

void SimWorld::place_traffic() {
  const RoadSpec& rd = scenario_.road;
  const uint64_t drive = options_.drive == DriveKind::Test ? 2 : 1;
  std::mt19937_64 rng(hash64(options_.seed, 0x7aff1c, drive));
  std::uniform_real_distribution<double> U(0.0, 1.0);
  const double span = road_.s_max() - road_.s_min();
  const auto n = static_cast<size_t>(std::llround(scenario_.traffic.vehicles_per_km * span / 1000.0));
  uint32_t id = 0;
  for (size_t i = 0; i < n; ++i) {
    TrafficVehicle v;
    v.id = id++;
    v.is_truck = U(rng) < scenario_.traffic.truck_share;
    if (v.is_truck) {
      v.length = 16.0 + 6.0 * U(rng), v.width = 2.6, v.height = 4.1;
    } else {
      v.length = 4.4 + 0.8 * U(rng), v.width = 1.85, v.height = 1.5;
    }
    const bool same_direction = rd.lanes >= 2 && U(rng) < 0.5;
    v.s0 = road_.s_min() + span * U(rng);
    if (same_direction) {
      v.lane = 1 + static_cast<int>(U(rng) * (rd.lanes - 1));
      v.lateral = road_.lane_center(v.lane);
      v.speed = 22.0 + 11.0 * U(rng);
    } else {
      v.lane = static_cast<int>(U(rng) * rd.lanes);
      v.lateral = -road_.lane_center(v.lane);  // the opposite carriageway, mirrored
      v.speed = -(22.0 + 11.0 * U(rng));
    }
    traffic_.push_back(v);
  }
  // Occluders: trucks beside the ego at its speed over each occlusion stretch of this drive.
  const double ego_speed = scenario_.speed_kph / 3.6;
  const auto& list = options_.drive == DriveKind::Test ? scenario_.changes : scenario_.mapping_changes;
  for (const auto& c : list) {
    if (c.kind != "occlusion") continue;
    for (const char* side : {"left", "right"}) {
      if (c.side != "both" && c.side != side) continue;
      TrafficVehicle v;
      v.id = id++;
      v.length = 18.0 + 2.0 * U(rng);
      v.is_truck = true;
      const bool left = std::string(side) == "left";
      v.lane = left ? 1 : -1;
      v.lateral = left ? (rd.lanes >= 2 ? road_.lane_center(1) : road_.lane_center(0) + rd.lane_width)
                       : road_.lane_center(0) - rd.lane_width;
      v.s0 = 0.0;  // the ego starts at s = 0 and drives at its target speed: stay beside it
      v.speed = ego_speed;
      v.s_begin = c.start_m;
      v.s_end = c.end_m;
      traffic_.push_back(v);
    }
  }
}

}  // namespace

std::unique_ptr<World> World::build(const Scenario& scenario, const WorldOptions& options) {
  return std::make_unique<SimWorld>(scenario, options);
}

}  // namespace milepost::sim
