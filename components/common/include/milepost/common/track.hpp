#pragma once
// A pose track: samples in time order, where a time lies among them, and how two samples blend.
// The one search and blend behind every time series of poses here: the map builder's drive, the
// localizer's prior history and truth, the evaluation's truth and the simulator's log. Each
// sample type says which of its fields blend (a pose, and what else it carries); this header says
// how a pose blends: position linearly, orientation by slerp.
#include <algorithm>
#include <cstddef>

#include <Eigen/Geometry>

#include "milepost/common/time.hpp"

namespace milepost::track {

enum class Where {
  Before,  // before the first sample (or no samples)
  Inside,  // at a sample or between two
  After,   // after the last sample
};

// Where a time lies on a track: between samples `lower` and `upper` (the same index when the time
// is a sample's own), `fraction` of the way from the first to the second.
struct Span {
  Where where = Where::Before;
  size_t lower = 0;
  size_t upper = 0;
  double fraction = 0.0;
  bool exact() const { return lower == upper; }
};

// The fraction of the way from a to b at which t lies, from integer nanoseconds, so that
// positions at UTM scale keep full double precision.
inline double fraction(TimeNs a, TimeNs b, TimeNs t) {
  return static_cast<double>(t - a) / static_cast<double>(b - a);
}

// `samples`: a random-access sequence sorted by stamp_of (ascending, no stamp twice).
template <class Samples, class StampOf>
Span locate(const Samples& samples, TimeNs t, StampOf stamp_of) {
  Span span;
  if (samples.empty() || t < stamp_of(samples.front())) return span;
  if (t > stamp_of(samples.back())) {
    span.where = Where::After;
    span.lower = span.upper = samples.size() - 1;
    return span;
  }
  span.where = Where::Inside;
  const auto hi = std::lower_bound(samples.begin(), samples.end(), t,
                                   [&](const auto& s, TimeNs x) { return stamp_of(s) < x; });
  span.upper = static_cast<size_t>(hi - samples.begin());
  if (stamp_of(*hi) == t) {
    span.lower = span.upper;
    return span;
  }
  span.lower = span.upper - 1;
  span.fraction = fraction(stamp_of(samples[span.lower]), stamp_of(*hi), t);
  return span;
}

// The track of samples with a member `t`, the common case.
template <class Samples>
Span locate(const Samples& samples, TimeNs t) {
  return locate(samples, t, [](const auto& s) { return s.t; });
}

// The sample at t on a track of samples with a member `t`: a sample's own, or between two
// `blend(a, b, fraction)` with its t set to t. False outside the track (nothing extrapolated).
template <class Samples, class Sample, class Blend>
bool at(const Samples& samples, TimeNs t, Blend blend, Sample* out) {
  const Span span = locate(samples, t);
  if (span.where != Where::Inside) return false;
  if (span.exact()) {
    *out = samples[span.upper];
    return true;
  }
  *out = blend(samples[span.lower], samples[span.upper], span.fraction);
  out->t = t;
  return true;
}

// Linear blend, for positions, velocities and scalars.
template <class T>
T lerp(const T& a, const T& b, double f) {
  return a + f * (b - a);
}

// Orientation blend: slerp of unit quaternions, normalized again.
inline Eigen::Quaterniond slerp(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b, double f) {
  return a.slerp(f, b).normalized();
}

}  // namespace milepost::track
