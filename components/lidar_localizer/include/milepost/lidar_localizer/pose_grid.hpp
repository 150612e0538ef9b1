#pragma once
// The hypothesis grid of the pose-sampling MLE (DESIGN.md section 4, step 3; the paper's
// Algorithm 1): offsets along the body axes of the optimized pose (longitudinal, lateral) and in
// yaw. Index order: yaw outermost, then longitudinal, then lateral.
#include <Eigen/Core>

#include <cstddef>

namespace milepost::lidar_localizer {

struct PoseGridConfig {
  int longitudinal_steps = 20;
  int lateral_steps = 20;
  int yaw_steps = 20;
  double longitudinal_range_m = 1.0;  // hypotheses span -range .. +range, endpoints included
  double lateral_range_m = 0.5;
  double yaw_range_deg = 0.5;

  template <typename S>
  static void describe(S& s) {
    using C = PoseGridConfig;
    s.field("longitudinal_steps", &C::longitudinal_steps, "hypotheses along the body x axis").range(1, 200);
    s.field("lateral_steps", &C::lateral_steps, "hypotheses along the body y axis").range(1, 200);
    s.field("yaw_steps", &C::yaw_steps, "hypotheses in yaw").range(1, 200);
    s.field("longitudinal_range_m", &C::longitudinal_range_m, "half range along x, m").range(0.0, 10.0);
    s.field("lateral_range_m", &C::lateral_range_m, "half range along y, m").range(0.0, 10.0);
    s.field("yaw_range_deg", &C::yaw_range_deg, "half range in yaw, deg").range(0.0, 10.0);
  }
};

class PoseGrid {
 public:
  // `center` and `heading` are the optimized pose in the local map frame. Throws
  // std::invalid_argument on a step count below 1 or a negative range.
  PoseGrid(const PoseGridConfig& config, const Eigen::Vector2d& center, double heading);

  const PoseGridConfig& config() const { return config_; }
  int n_lon() const { return config_.longitudinal_steps; }
  int n_lat() const { return config_.lateral_steps; }
  int n_yaw() const { return config_.yaw_steps; }
  size_t size() const { return static_cast<size_t>(n_lon()) * n_lat() * n_yaw(); }
  size_t index(int k, int a, int b) const { return (static_cast<size_t>(k) * n_lon() + a) * n_lat() + b; }
  // The inverse of index: yaw k, longitudinal a, lateral b of hypothesis h.
  struct Indices {
    int k, a, b;
  };
  Indices indices(size_t h) const {
    const size_t per_yaw = static_cast<size_t>(n_lon()) * n_lat();
    return {static_cast<int>(h / per_yaw), static_cast<int>(h % per_yaw) / n_lat(), static_cast<int>(h % n_lat())};
  }
  // Whether `holds(n)` is true of every neighbour n of hypothesis h (the up to 26 around it in
  // the grid); stops at the first that fails. A local maximum: no neighbour is higher.
  template <typename Pred>
  bool all_neighbours(size_t h, Pred&& holds) const {
    const auto [k, a, b] = indices(h);
    for (int dk = -1; dk <= 1; ++dk) {
      for (int da = -1; da <= 1; ++da) {
        for (int db = -1; db <= 1; ++db) {
          const int kk = k + dk, aa = a + da, bb = b + db;
          if ((dk == 0 && da == 0 && db == 0) || kk < 0 || aa < 0 || bb < 0 || kk >= n_yaw() || aa >= n_lon() ||
              bb >= n_lat()) {
            continue;
          }
          if (!holds(index(kk, aa, bb))) return false;
        }
      }
    }
    return true;
  }
  // Hypotheses on axis 0 (longitudinal), 1 (lateral) or 2 (yaw); 0 for another axis.
  int steps(int axis) const { return axis == 0 ? n_lon() : axis == 1 ? n_lat() : axis == 2 ? n_yaw() : 0; }

  double lon_step() const { return lon_step_; }  // m between neighbouring hypotheses (0 for one step)
  double lat_step() const { return lat_step_; }
  double yaw_step() const { return yaw_step_; }  // rad
  double lon_offset(int a) const { return (a - lon_origin_) * lon_step_; }
  double lat_offset(int b) const { return (b - lat_origin_) * lat_step_; }
  double yaw_offset(int k) const { return (k - yaw_origin_) * yaw_step_; }
  // The (fractional) index of the centre on each axis: the middle, (n - 1) / 2, unless spanned.
  double lon_origin() const { return lon_origin_; }
  double lat_origin() const { return lat_origin_; }
  double yaw_origin() const { return yaw_origin_; }

  // The hypotheses first .. first + count - 1 of this grid's numbering on one axis (0
  // longitudinal, 1 lateral, 2 yaw; first may be negative or beyond the last), every other axis as
  // it is: the same centre, heading (so the same translation axes) and steps, so a hypothesis both
  // grids hold is the same pose in each. Its config's range on that axis is half the span. Throws
  // std::invalid_argument on another axis, count < 1, or an axis of one hypothesis.
  PoseGrid span(int axis, int first, int count) const;

  const Eigen::Vector2d& center() const { return center_; }
  double heading() const { return heading_; }
  const Eigen::Vector2d& forward() const { return forward_; }  // unit body x at the optimized pose
  const Eigen::Vector2d& left() const { return left_; }        // unit body y
  // The translation of hypothesis (a, b) relative to the centre, local frame.
  Eigen::Vector2d offset(int a, int b) const { return lon_offset(a) * forward_ + lat_offset(b) * left_; }

 private:
  PoseGridConfig config_;
  Eigen::Vector2d center_;
  double heading_;
  Eigen::Vector2d forward_, left_;
  double lon_step_ = 0.0, lat_step_ = 0.0, yaw_step_ = 0.0;
  double lon_origin_ = 0.0, lat_origin_ = 0.0, yaw_origin_ = 0.0;
};

}  // namespace milepost::lidar_localizer
