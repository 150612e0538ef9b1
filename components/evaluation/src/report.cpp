#include "milepost/evaluation/report.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "metrics_json.hpp"
#include "milepost/common/json_writer.hpp"
#include "milepost/common/status.hpp"

namespace milepost::evaluation {
namespace {

using Json = text::JsonWriter;

std::string fixed(double v, int digits) {
  if (!std::isfinite(v)) return "-";
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", digits, v);
  return buf;
}

std::string pad(const std::string& s, size_t width) {
  return s.size() >= width ? s + " " : s + std::string(width - s.size(), ' ');
}

std::string lpad(const std::string& s, size_t width) {
  return s.size() >= width ? " " + s : std::string(width - s.size(), ' ') + s;
}

std::string row(const std::string& metric, const std::string& value, const std::string& threshold,
                const std::string& result) {
  return pad(metric, 30) + lpad(value, 12) + "  " + pad(threshold, 14) + result + "\n";
}

const char* verdict(bool pass) { return pass ? "pass" : "FAIL"; }

void axis_json(Json& j, const char* name, const AxisMetrics& a, const char* unit) {
  j.key(name).open('{');
  j.key(std::string("rmse_") + unit).value(a.rmse);
  j.key(std::string("max_abs_") + unit).value(a.max_abs);
  j.key(std::string("mean_") + unit).value(a.mean);
  j.key("failed_frames").value(a.failed);
  j.close('}');
}

struct Tally {
  uint64_t clips = 0;
  uint64_t passed = 0;
};

// Categories in order of first appearance.
std::vector<std::pair<std::string, Tally>> tally_by_category(const std::vector<ClipReport>& clips) {
  std::vector<std::pair<std::string, Tally>> out;
  for (const ClipReport& c : clips) {
    const std::string cat = clip_category(c.name);
    auto it = std::find_if(out.begin(), out.end(), [&](const auto& e) { return e.first == cat; });
    if (it == out.end()) it = out.insert(out.end(), {cat, Tally{}});
    ++it->second.clips;
    if (c.evaluation.metrics.passed) ++it->second.passed;
  }
  return out;
}

}  // namespace

std::string clip_category(const std::string& name) {
  const size_t at = name.find('_');
  return at == std::string::npos || at == 0 ? name : name.substr(0, at);
}

std::string clip_table(const ClipReport& clip, const EvaluationConfig& config) {
  const ClipMetrics& m = clip.evaluation.metrics;
  const Thresholds& t = config.thresholds;
  std::ostringstream o;
  o << "clip " << clip.name << ": " << clip.estimate_topic << " (" << type_name(clip.estimate_type) << ") in "
    << clip.estimate_file << " against " << clip.truth_topic << " in " << clip.truth_file << "\n";
  o << "frames: " << m.frames << " evaluated of " << m.estimates << " estimates (" << m.outside_truth
    << " outside the truth, " << m.in_truth_gap << " in truth gaps, " << m.rejected << " rejected"
    << (config.from_first_ok ? ", " + std::to_string(m.before_first_ok) + " before the first OK" : std::string()) << "); "
    << fixed(m.distance_m, 1) << " m, " << fixed(m.duration_s, 1) << " s\n\n";
  o << row("metric", "value", "threshold", "result");
  o << row("lateral RMSE (m)", fixed(m.lateral.rmse, 4), "", "");
  o << row("lateral max |error| (m)", fixed(m.lateral.max_abs, 4), "<= " + fixed(t.lateral_m, 2),
           verdict(m.lateral.failed == 0));
  o << row("longitudinal RMSE (m)", fixed(m.longitudinal.rmse, 4), "", "");
  o << row("longitudinal max |error| (m)", fixed(m.longitudinal.max_abs, 4), "<= " + fixed(t.longitudinal_m, 2),
           verdict(m.longitudinal.failed == 0));
  o << row("yaw RMSE (deg)", fixed(m.yaw.rmse, 4), "", "");
  o << row("yaw max |error| (deg)", fixed(m.yaw.max_abs, 4), "<= " + fixed(t.yaw_deg, 2), verdict(m.yaw.failed == 0));
  o << row("vertical RMSE (m)", fixed(m.vertical.rmse, 4), "", "");
  o << row("vertical max |error| (m)", fixed(m.vertical.max_abs, 4), "", "");
  o << row("failed frames (%)", fixed(m.fail_percent, 2) + " (" + std::to_string(m.failed_frames) + ")", "0",
           verdict(m.failed_frames == 0));
  if (m.nees.frames > 0) {
    o << row("NEES mean", fixed(m.nees.mean, 3), "expect " + fixed(m.nees.expected, 2), "");
    o << row("NEES within " + fixed(100.0 * m.nees.confidence, 0) + "% bound (%)",
             fixed(100.0 * m.nees.within_bound_share, 1), "expect " + fixed(100.0 * m.nees.confidence, 0), "");
  } else {
    o << row("NEES", "-", "", "(no covariance reported)");
  }
  o << row("failed frames flagged (%)",
           m.integrity.failed ? fixed(100.0 * m.integrity.failed_flagged_share(), 1) : std::string("-"), ">= 99", "");
  o << row("good frames flagged (%)", fixed(100.0 * m.integrity.good_flagged_share(), 1), "<= 5", "");
  o << row("availability (% OK)", fixed(100.0 * m.availability, 2), "", "");
  o << row("status OK / DEGRADED / LOST",
           std::to_string(m.status.ok) + " / " + std::to_string(m.status.degraded) + " / " +
               std::to_string(m.status.lost),
           "", "");
  o << "\nclip " << clip.name << ": " << (m.passed ? "PASS" : "FAIL") << "\n";
  return o.str();
}

std::string summary_table(const std::vector<ClipReport>& clips, const EvaluationConfig& config) {
  const Thresholds& t = config.thresholds;
  size_t name_width = 4;
  for (const ClipReport& c : clips) name_width = std::max(name_width, c.name.size());
  std::ostringstream o;
  o << "thresholds: lateral " << fixed(t.lateral_m, 2) << " m, longitudinal " << fixed(t.longitudinal_m, 2)
    << " m, yaw " << fixed(t.yaw_deg, 2) << " deg\n";
  o << pad("clip", name_width + 2) << lpad("frames", 8) << lpad("lat RMSE", 10) << lpad("lat max", 10)
    << lpad("lon RMSE", 10) << lpad("lon max", 10) << lpad("yaw RMSE", 10) << lpad("yaw max", 10)
    << lpad("fail %", 8) << lpad("avail %", 9) << "  result\n";
  size_t passed = 0;
  for (const ClipReport& c : clips) {
    const ClipMetrics& m = c.evaluation.metrics;
    if (m.passed) ++passed;
    o << pad(c.name, name_width + 2) << lpad(std::to_string(m.frames), 8) << lpad(fixed(m.lateral.rmse, 3), 10)
      << lpad(fixed(m.lateral.max_abs, 3), 10) << lpad(fixed(m.longitudinal.rmse, 3), 10)
      << lpad(fixed(m.longitudinal.max_abs, 3), 10) << lpad(fixed(m.yaw.rmse, 3), 10)
      << lpad(fixed(m.yaw.max_abs, 3), 10) << lpad(fixed(m.fail_percent, 2), 8)
      << lpad(fixed(100.0 * m.availability, 1), 9) << "  " << (m.passed ? "PASS" : "FAIL") << "\n";
  }
  o << "clips passed: " << passed << " / " << clips.size() << "\n";
  const auto categories = tally_by_category(clips);
  if (categories.size() > 1) {
    o << "by category:";
    for (size_t i = 0; i < categories.size(); ++i) {
      o << (i ? ", " : " ") << categories[i].first << " " << categories[i].second.passed << " / "
        << categories[i].second.clips;
    }
    o << "\n";
  }
  return o.str();
}

void write_thresholds(text::JsonWriter& j, const Thresholds& t) {
  j.open('{');
  j.key("lateral_m").value(t.lateral_m);
  j.key("longitudinal_m").value(t.longitudinal_m);
  j.key("yaw_deg").value(t.yaw_deg);
  j.close('}');
}

void write_metrics(text::JsonWriter& j, const ClipMetrics& m) {
  j.key("estimates").value(m.estimates);
  j.key("frames").value(m.frames);
  j.key("outside_truth").value(m.outside_truth);
  j.key("in_truth_gap").value(m.in_truth_gap);
  j.key("rejected").value(m.rejected);
  j.key("before_first_ok").value(m.before_first_ok);
  j.key("failed_frames").value(m.failed_frames);
  j.key("fail_percent").value(m.fail_percent);
  axis_json(j, "lateral", m.lateral, "m");
  axis_json(j, "longitudinal", m.longitudinal, "m");
  axis_json(j, "vertical", m.vertical, "m");
  axis_json(j, "yaw", m.yaw, "deg");
  j.key("nees").open('{');
  j.key("frames").value(m.nees.frames);
  j.key("skipped").value(m.nees.skipped);
  const double none = std::nan("");
  j.key("mean").value(m.nees.frames > 0 ? m.nees.mean : none);
  j.key("expected").value(m.nees.frames > 0 ? m.nees.expected : none);
  j.key("normalized_mean").value(m.nees.frames > 0 ? m.nees.normalized_mean : none);
  j.key("confidence").value(m.nees.confidence);
  j.key("within_bound_share").value(m.nees.frames > 0 ? m.nees.within_bound_share : none);
  j.close('}');
  j.key("integrity").open('{');
  j.key("failed_frames").value(m.integrity.failed);
  j.key("failed_flagged").value(m.integrity.failed_flagged);
  j.key("good_frames").value(m.integrity.good);
  j.key("good_flagged").value(m.integrity.good_flagged);
  j.key("failed_flagged_share").value(m.integrity.failed ? m.integrity.failed_flagged_share() : none);
  j.key("good_flagged_share").value(m.integrity.good_flagged_share());
  j.close('}');
  j.key("availability").value(m.availability);
  j.key("status").open('{');
  j.key("ok").value(m.status.ok);
  j.key("degraded").value(m.status.degraded);
  j.key("lost").value(m.status.lost);
  j.close('}');
  j.key("distance_m").value(m.distance_m);
  j.key("duration_s").value(m.duration_s);
}

namespace {

double number(const YAML::Node& n, const std::string& key, const std::string& where) {
  const YAML::Node v = n[key];
  if (!v) throw InputError(where + ": no '" + key + "'");
  if (v.IsNull()) return std::nan("");
  return v.as<double>();
}

uint64_t count(const YAML::Node& n, const std::string& key, const std::string& where) {
  const YAML::Node v = n[key];
  if (!v || v.IsNull()) throw InputError(where + ": no '" + key + "'");
  return v.as<uint64_t>();
}

AxisMetrics read_axis(const YAML::Node& n, const std::string& name, const std::string& unit, const std::string& where) {
  const YAML::Node a = n[name];
  if (!a) throw InputError(where + ": no '" + name + "'");
  const std::string w = where + "." + name;
  return {number(a, "rmse_" + unit, w), number(a, "max_abs_" + unit, w), number(a, "mean_" + unit, w),
          count(a, "failed_frames", w)};
}

}  // namespace

ClipMetrics read_metrics(const YAML::Node& n, const std::string& where) {
  ClipMetrics m;
  m.estimates = count(n, "estimates", where);
  m.frames = count(n, "frames", where);
  m.outside_truth = count(n, "outside_truth", where);
  m.in_truth_gap = count(n, "in_truth_gap", where);
  m.rejected = count(n, "rejected", where);
  m.before_first_ok = count(n, "before_first_ok", where);
  m.failed_frames = count(n, "failed_frames", where);
  m.fail_percent = number(n, "fail_percent", where);
  m.lateral = read_axis(n, "lateral", "m", where);
  m.longitudinal = read_axis(n, "longitudinal", "m", where);
  m.vertical = read_axis(n, "vertical", "m", where);
  m.yaw = read_axis(n, "yaw", "deg", where);
  const YAML::Node nees = n["nees"];
  if (!nees) throw InputError(where + ": no 'nees'");
  m.nees.frames = count(nees, "frames", where + ".nees");
  m.nees.skipped = count(nees, "skipped", where + ".nees");
  m.nees.mean = number(nees, "mean", where + ".nees");
  m.nees.expected = number(nees, "expected", where + ".nees");
  m.nees.normalized_mean = number(nees, "normalized_mean", where + ".nees");
  m.nees.confidence = number(nees, "confidence", where + ".nees");
  m.nees.within_bound_share = number(nees, "within_bound_share", where + ".nees");
  const YAML::Node in = n["integrity"];
  if (!in) throw InputError(where + ": no 'integrity'");
  m.integrity.failed = count(in, "failed_frames", where + ".integrity");
  m.integrity.failed_flagged = count(in, "failed_flagged", where + ".integrity");
  m.integrity.good = count(in, "good_frames", where + ".integrity");
  m.integrity.good_flagged = count(in, "good_flagged", where + ".integrity");
  m.availability = number(n, "availability", where);
  const YAML::Node st = n["status"];
  if (!st) throw InputError(where + ": no 'status'");
  m.status.ok = count(st, "ok", where + ".status");
  m.status.degraded = count(st, "degraded", where + ".status");
  m.status.lost = count(st, "lost", where + ".status");
  m.distance_m = number(n, "distance_m", where);
  m.duration_s = number(n, "duration_s", where);
  m.passed = m.failed_frames == 0;
  return m;
}

std::string to_json(const std::vector<ClipReport>& clips, const EvaluationConfig& config) {
  Json j;
  j.open('{');
  j.key("thresholds");
  write_thresholds(j, config.thresholds);
  j.key("clips").open('[');
  uint64_t passed = 0;
  for (const ClipReport& c : clips) {
    const ClipMetrics& m = c.evaluation.metrics;
    if (m.passed) ++passed;
    j.open('{');
    j.key("name").value(c.name);
    j.key("passed").value(m.passed);
    j.key("truth_file").value(c.truth_file);
    j.key("truth_topic").value(c.truth_topic);
    j.key("estimate_file").value(c.estimate_file);
    j.key("estimate_topic").value(c.estimate_topic);
    j.key("estimate_type").value(type_name(c.estimate_type));
    write_metrics(j, m);
    j.close('}');
  }
  j.close(']');
  j.key("totals").open('{');
  j.key("clips").value(static_cast<uint64_t>(clips.size()));
  j.key("passed").value(passed);
  j.key("failed").value(static_cast<uint64_t>(clips.size()) - passed);
  j.key("categories").open('{');
  for (const auto& [name, t] : tally_by_category(clips)) {
    j.key(name).open('{');
    j.key("clips").value(t.clips);
    j.key("passed").value(t.passed);
    j.close('}');
  }
  j.close('}');
  j.close('}');
  j.close('}');
  return j.str();
}

std::string frames_csv(const ClipReport& clip) {
  std::ostringstream out;
  out << "stamp_ns,time_s,distance_m,longitudinal_m,lateral_m,vertical_m,yaw_deg,sigma_longitudinal_m,"
         "sigma_lateral_m,sigma_yaw_deg,status,nees,nees_dof,fails,flagged\n";
  char line[512];
  for (const FrameError& f : clip.evaluation.frames) {
    std::snprintf(line, sizeof line, "%lld,%.3f,%.3f,%.4f,%.4f,%.4f,%.5f,%.4f,%.4f,%.5f,%s,%.4g,%d,%d,%d\n",
                  static_cast<long long>(f.stamp), f.time_s, f.distance_m, f.longitudinal_m, f.lateral_m, f.vertical_m,
                  f.yaw_rad * kDegPerRad, f.sigma_longitudinal_m, f.sigma_lateral_m, f.sigma_yaw_rad * kDegPerRad,
                  status_name(f.status), f.nees, f.nees_dof, f.fails() ? 1 : 0, f.flagged() ? 1 : 0);
    out << line;
  }
  return out.str();
}

}  // namespace milepost::evaluation
