#include "milepost/evaluation/truth.hpp"

#include <algorithm>
#include <cmath>

namespace milepost::evaluation {
namespace {

bool finite(const TruthSample& s) {
  return s.position.allFinite() && s.orientation.coeffs().allFinite() && std::isfinite(s.odometer);
}

}  // namespace

TruthTrajectory::TruthTrajectory(std::vector<TruthSample> samples, TimeNs max_gap) : max_gap_(max_gap) {
  std::stable_sort(samples.begin(), samples.end(),
                   [](const TruthSample& a, const TruthSample& b) { return a.stamp < b.stamp; });
  samples_.reserve(samples.size());
  for (TruthSample& s : samples) {
    const double norm = s.orientation.norm();
    if (!finite(s) || !(norm > 1e-9) || (!samples_.empty() && samples_.back().stamp == s.stamp)) {
      ++rejected_;
      continue;
    }
    s.orientation.coeffs() /= norm;
    samples_.push_back(s);
  }
}

TimeNs TruthTrajectory::start() const { return samples_.empty() ? 0 : samples_.front().stamp; }
TimeNs TruthTrajectory::end() const { return samples_.empty() ? 0 : samples_.back().stamp; }

TruthLookup TruthTrajectory::at(TimeNs stamp) const {
  TruthLookup out;
  if (samples_.empty() || stamp < samples_.front().stamp || stamp > samples_.back().stamp) return out;
  auto hi = std::lower_bound(samples_.begin(), samples_.end(), stamp,
                             [](const TruthSample& s, TimeNs t) { return s.stamp < t; });
  if (hi->stamp == stamp) {
    out.coverage = TruthCoverage::Inside;
    out.sample = *hi;
    return out;
  }
  const TruthSample& b = *hi;
  const TruthSample& a = *(hi - 1);
  if (b.stamp - a.stamp > max_gap_) {
    out.coverage = TruthCoverage::Gap;
    return out;
  }
  // The fraction from integer nanoseconds, so UTM-scale positions keep full double precision.
  const double f = static_cast<double>(stamp - a.stamp) / static_cast<double>(b.stamp - a.stamp);
  out.coverage = TruthCoverage::Inside;
  out.sample.stamp = stamp;
  out.sample.position = a.position + f * (b.position - a.position);
  out.sample.orientation = a.orientation.slerp(f, b.orientation).normalized();
  out.sample.odometer = a.odometer + f * (b.odometer - a.odometer);
  return out;
}

}  // namespace milepost::evaluation
