#include "milepost/evaluation/truth.hpp"

#include <algorithm>
#include <cmath>

#include "milepost/common/track.hpp"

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
  const track::Span span = track::locate(samples_, stamp, [](const TruthSample& s) { return s.stamp; });
  if (span.where != track::Where::Inside) return out;
  out.coverage = TruthCoverage::Inside;
  if (span.exact()) {
    out.sample = samples_[span.upper];
    return out;
  }
  const TruthSample& a = samples_[span.lower];
  const TruthSample& b = samples_[span.upper];
  if (b.stamp - a.stamp > max_gap_) {
    out.coverage = TruthCoverage::Gap;
    return out;
  }
  out.sample.stamp = stamp;
  out.sample.position = track::lerp(a.position, b.position, span.fraction);
  out.sample.orientation = track::slerp(a.orientation, b.orientation, span.fraction);
  out.sample.odometer = track::lerp(a.odometer, b.odometer, span.fraction);
  return out;
}

}  // namespace milepost::evaluation
