#include "milepost/evaluation/benchmark.hpp"

#include <fnmatch.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "metrics_json.hpp"
#include "milepost/common/json_writer.hpp"
#include "milepost/common/text.hpp"
#include "milepost/evaluation/report.hpp"

namespace milepost::evaluation::benchmark {
namespace {

uint64_t parse_unsigned(const std::string& text, const std::string& what) {
  if (text.empty() || text.find_first_not_of("0123456789") != std::string::npos || text.size() > 18) {
    throw std::invalid_argument(what + ": '" + text + "' is not a whole number");
  }
  return std::stoull(text);
}

std::string num(double v, int digits) { return std::isfinite(v) ? text::fixed(v, digits) : std::string("-"); }
std::string pct(double share, int digits = 1) { return num(100.0 * share, digits); }

// The paper's groups: urban (accuracy), typical highway, and the challenging categories.
const std::vector<std::string>& challenging() {
  static const std::vector<std::string> c = {"repavement", "terrain", "occlusion"};
  return c;
}

std::vector<std::string> categories_of(const std::vector<ClipResult>& results) {
  std::vector<std::string> out;
  for (const ClipResult& r : results) {
    if (std::find(out.begin(), out.end(), r.spec.category()) == out.end()) out.push_back(r.spec.category());
  }
  std::sort(out.begin(), out.end());
  return out;
}

const ClipMetrics* metrics_of(const ClipResult& r, const std::string& topic) {
  const auto it = r.topics.find(topic);
  return it == r.topics.end() ? nullptr : &it->second;
}

void pooled_json(text::JsonWriter& j, const Pooled& p) {
  j.open('{');
  j.key("clips").value(p.clips);
  j.key("passed").value(p.passed);
  j.key("frames").value(p.frames);
  j.key("failed_frames").value(p.failed_frames);
  j.key("lateral_rmse_m").value(p.lateral_rmse);
  j.key("lateral_max_m").value(p.lateral_max);
  j.key("longitudinal_rmse_m").value(p.longitudinal_rmse);
  j.key("longitudinal_max_m").value(p.longitudinal_max);
  j.key("yaw_rmse_deg").value(p.yaw_rmse_deg);
  j.key("yaw_max_deg").value(p.yaw_max_deg);
  j.key("nees_normalized_mean").value(p.nees_normalized);
  j.key("availability").value(p.availability);
  j.key("failed_flagged_share").value(p.integrity.failed ? p.integrity.failed_flagged_share() : std::nan(""));
  j.key("good_flagged_share").value(p.integrity.good_flagged_share());
  j.close('}');
}

}  // namespace

std::string ClipSpec::name() const { return scenario + "_s" + std::to_string(seed); }
std::string ClipSpec::category() const { return clip_category(scenario); }

std::pair<uint64_t, uint64_t> parse_seeds(const std::string& text) {
  const size_t dash = text.find('-');
  if (dash == std::string::npos) {
    const uint64_t s = parse_unsigned(text, "seeds");
    return {s, s};
  }
  const uint64_t a = parse_unsigned(text.substr(0, dash), "seeds"), b = parse_unsigned(text.substr(dash + 1), "seeds");
  if (a > b) throw std::invalid_argument("seeds: '" + text + "' runs backwards");
  if (b - a >= 10000) throw std::invalid_argument("seeds: '" + text + "' is more than 10000 seeds");
  return {a, b};
}

Shard parse_shard(const std::string& text) {
  const size_t slash = text.find('/');
  if (slash == std::string::npos) throw std::invalid_argument("shard: '" + text + "' must be i/N");
  const uint64_t i = parse_unsigned(text.substr(0, slash), "shard"), n = parse_unsigned(text.substr(slash + 1), "shard");
  if (n < 1 || n > 100000 || i >= n) throw std::invalid_argument("shard: '" + text + "' needs 0 <= i < N");
  return {static_cast<int>(i), static_cast<int>(n)};
}

std::vector<std::string> select_scenarios(const std::vector<std::string>& names, const std::string& globs) {
  std::vector<std::string> out;
  std::stringstream in(globs);
  std::string glob;
  while (std::getline(in, glob, ',')) {
    if (glob.empty()) continue;
    bool any = false;
    for (const std::string& n : names) {
      if (fnmatch(glob.c_str(), n.c_str(), 0) != 0) continue;
      any = true;
      if (std::find(out.begin(), out.end(), n) == out.end()) out.push_back(n);
    }
    if (!any) throw std::invalid_argument("scenarios: '" + glob + "' matches no scenario of the catalog");
  }
  if (out.empty()) throw std::invalid_argument("scenarios: '" + globs + "' selects nothing");
  return out;
}

std::vector<ClipSpec> plan(const std::vector<std::string>& scenarios, std::pair<uint64_t, uint64_t> seeds,
                           const Shard& shard) {
  std::vector<ClipSpec> all;
  for (const std::string& s : scenarios) {
    for (uint64_t seed = seeds.first; seed <= seeds.second; ++seed) all.push_back({s, seed});
  }
  std::vector<ClipSpec> out;
  for (size_t k = static_cast<size_t>(shard.index); k < all.size(); k += static_cast<size_t>(shard.count)) {
    out.push_back(all[k]);
  }
  return out;
}

bool ClipResult::passed() const {
  const ClipMetrics* m = metrics_of(*this, "output");
  return m && m->passed;
}

namespace {

// One clip's result: what result.json holds, and each element of the report's "clips".
void write_clip(text::JsonWriter& j, const ClipResult& r) {
  j.open('{');
  j.key("name").value(r.spec.name());
  j.key("scenario").value(r.spec.scenario);
  j.key("seed").value(r.spec.seed);
  j.key("category").value(r.spec.category());
  j.key("length_m").value(r.length_m);
  j.key("preset").value(r.preset);
  j.key("mode").value(r.mode);
  j.key("run_key").value(r.run_key);
  j.key("passed").value(r.passed());
  j.key("plot").value(r.plot);
  j.key("localizer_ms_per_scan").value(r.localizer_ms_per_scan);
  j.key("times_s").open('{');
  j.key("generate").value(r.times.generate_s);
  j.key("map").value(r.times.map_s);
  j.key("offline").value(r.times.offline_s);
  j.key("evaluate").value(r.times.evaluate_s);
  j.close('}');
  j.key("topics").open('{');
  for (const std::string& t : evaluated_topics()) {
    const ClipMetrics* m = metrics_of(r, t);
    if (!m) continue;
    j.key(t).open('{');
    write_metrics(j, *m);
    j.close('}');
  }
  j.close('}');
  j.close('}');
}

}  // namespace

std::string to_json(const ClipResult& r) {
  text::JsonWriter j;
  write_clip(j, r);
  return j.str();
}

ClipResult clip_result_from_json(const std::string& text, const std::string& file) {
  YAML::Node n;
  try {
    n = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw InputError(file + ": not JSON: " + e.what());
  }
  if (!n.IsMap()) throw InputError(file + ": not a clip result (an object)");
  auto need = [&](const char* key) {
    if (!n[key]) throw InputError(file + ": no '" + key + "'");
    return n[key];
  };
  ClipResult r;
  try {
    r.spec.scenario = need("scenario").as<std::string>();
    r.spec.seed = need("seed").as<uint64_t>();
    r.length_m = need("length_m").as<double>();
    r.preset = need("preset").as<std::string>();
    r.mode = need("mode").as<std::string>();
    r.run_key = need("run_key").as<std::string>();
    r.plot = need("plot").as<std::string>();
    r.localizer_ms_per_scan = need("localizer_ms_per_scan").as<double>();
    const YAML::Node t = need("times_s");
    r.times = {t["generate"].as<double>(), t["map"].as<double>(), t["offline"].as<double>(), t["evaluate"].as<double>()};
    const YAML::Node topics = need("topics");
    for (const std::string& name : evaluated_topics()) {
      if (topics[name]) r.topics[name] = read_metrics(topics[name], file + ": topics." + name);
    }
  } catch (const YAML::Exception& e) {
    throw InputError(file + ": " + e.what());
  }
  return r;
}

Pooled pool(const std::vector<ClipResult>& results, const std::string& topic, const std::string& category) {
  Pooled p;
  double lat2 = 0.0, lon2 = 0.0, yaw2 = 0.0, nees = 0.0, ok = 0.0;
  uint64_t nees_frames = 0;
  for (const ClipResult& r : results) {
    if (!category.empty() && r.spec.category() != category) continue;
    const ClipMetrics* m = metrics_of(r, topic);
    if (!m) continue;
    ++p.clips;
    if (m->passed) ++p.passed;
    const double n = static_cast<double>(m->frames);
    p.frames += m->frames;
    p.failed_frames += m->failed_frames;
    lat2 += n * m->lateral.rmse * m->lateral.rmse;
    lon2 += n * m->longitudinal.rmse * m->longitudinal.rmse;
    yaw2 += n * m->yaw.rmse * m->yaw.rmse;
    p.lateral_max = std::max(p.lateral_max, m->lateral.max_abs);
    p.longitudinal_max = std::max(p.longitudinal_max, m->longitudinal.max_abs);
    p.yaw_max_deg = std::max(p.yaw_max_deg, m->yaw.max_abs);
    if (m->nees.frames > 0 && std::isfinite(m->nees.normalized_mean)) {
      nees += static_cast<double>(m->nees.frames) * m->nees.normalized_mean;
      nees_frames += m->nees.frames;
    }
    ok += n * m->availability;
    p.integrity.failed += m->integrity.failed;
    p.integrity.failed_flagged += m->integrity.failed_flagged;
    p.integrity.good += m->integrity.good;
    p.integrity.good_flagged += m->integrity.good_flagged;
  }
  if (p.frames > 0) {
    const double n = static_cast<double>(p.frames);
    p.lateral_rmse = std::sqrt(lat2 / n);
    p.longitudinal_rmse = std::sqrt(lon2 / n);
    p.yaw_rmse_deg = std::sqrt(yaw2 / n);
    p.availability = ok / n;
  }
  p.nees_normalized = nees_frames > 0 ? nees / static_cast<double>(nees_frames) : std::nan("");
  return p;
}

std::string report_markdown(const std::vector<ClipResult>& results, const ReportInfo& info) {
  std::ostringstream o;
  const Thresholds& t = info.thresholds;
  o << "# " << info.title << "\n\n";
  if (!info.command.empty()) o << "`" << info.command << "`\n\n";
  const Pooled all = pool(results, "output");
  o << all.passed << " of " << all.clips << " clips pass on `/localization/output` (a clip fails when any frame has |lateral| > "
    << num(t.lateral_m, 2) << " m, |longitudinal| > " << num(t.longitudinal_m, 2) << " m or |yaw| > " << num(t.yaw_deg, 2)
    << " deg; frames scored from the first OK estimate on).\n\n";

  auto row = [&](const std::string& name, const Pooled& p) {
    o << "| " << name << " | " << (p.clips - p.passed) << " / " << p.clips << " | "
      << num(p.frames ? 100.0 * static_cast<double>(p.failed_frames) / static_cast<double>(p.frames) : 0.0, 2) << " | "
      << num(p.lateral_rmse, 3) << " / " << num(p.lateral_max, 3) << " | " << num(p.longitudinal_rmse, 3) << " / "
      << num(p.longitudinal_max, 3) << " | " << num(p.yaw_rmse_deg, 3) << " / " << num(p.yaw_max_deg, 3) << " |\n";
  };
  const std::vector<std::string> cats = categories_of(results);
  o << "## Clip fails per category (`/localization/output`)\n\n"
    << "| category | clip fails | frame fails (%) | lateral RMSE / max (m) | longitudinal RMSE / max (m) | yaw RMSE / max (deg) |\n"
    << "|---|---|---|---|---|---|\n";
  for (const std::string& c : cats) row(c, pool(results, "output", c));
  row("**all**", all);

  if (std::find(cats.begin(), cats.end(), "urban") != cats.end()) {
    o << "\n## Urban accuracy (RMSE, `/localization/output`)\n\n"
      << "| clip | lateral (m) | longitudinal (m) | yaw (deg) | result |\n|---|---|---|---|---|\n";
    for (const ClipResult& r : results) {
      const ClipMetrics* m = metrics_of(r, "output");
      if (r.spec.category() != "urban" || !m) continue;
      o << "| " << r.spec.name() << " | " << num(m->lateral.rmse, 3) << " | " << num(m->longitudinal.rmse, 3) << " | "
        << num(m->yaw.rmse, 3) << " | " << (m->passed ? "pass" : "FAIL") << " |\n";
    }
    const Pooled u = pool(results, "output", "urban");
    o << "| **all** | " << num(u.lateral_rmse, 3) << " | " << num(u.longitudinal_rmse, 3) << " | " << num(u.yaw_rmse_deg, 3)
      << " | " << u.passed << " / " << u.clips << " pass |\n";
  }
  if (std::find(cats.begin(), cats.end(), "highway") != cats.end()) {
    o << "\n## Typical highway (`/localization/output`; the paper: 0 clip fails, RMSE 0.022 / 0.031 m / 0.038 deg)\n\n"
      << "| clip fails | frame fails (%) | lateral RMSE / max (m) | longitudinal RMSE / max (m) | yaw RMSE / max (deg) |\n"
      << "|---|---|---|---|---|\n";
    const Pooled h = pool(results, "output", "highway");
    o << "| " << (h.clips - h.passed) << " / " << h.clips << " | "
      << num(h.frames ? 100.0 * static_cast<double>(h.failed_frames) / static_cast<double>(h.frames) : 0.0, 2) << " | "
      << num(h.lateral_rmse, 3) << " / " << num(h.lateral_max, 3) << " | " << num(h.longitudinal_rmse, 3) << " / "
      << num(h.longitudinal_max, 3) << " | " << num(h.yaw_rmse_deg, 3) << " / " << num(h.yaw_max_deg, 3) << " |\n";
  }
  bool any_challenging = false;
  for (const std::string& c : challenging()) any_challenging = any_challenging || std::count(cats.begin(), cats.end(), c);
  if (any_challenging) {
    o << "\n## Challenging categories (clip fails; the paper: 0 in each)\n\n"
      << "| category | output | ESKF | LiDAR pose |\n|---|---|---|---|\n";
    for (const std::string& c : challenging()) {
      if (!std::count(cats.begin(), cats.end(), c)) continue;
      o << "| " << c;
      for (const char* topic : {"output", "eskf", "lidar_pose"}) {
        const Pooled p = pool(results, topic, c);
        o << " | " << (p.clips - p.passed) << " / " << p.clips;
      }
      o << " |\n";
    }
  }
  o << "\n## Consistency and integrity per category\n\n"
    << "NEES / dof: mean over frames, 1 when the reported covariance matches the error (target 0.5-2). Flagged: a frame "
       "with status DEGRADED or LOST, or, for a failed frame, a 3-sigma that covers its error (targets: failed frames "
       ">= 99 %, good frames <= 5 %).\n\n"
    << "| category | NEES/dof LiDAR pose | NEES/dof ESKF | NEES/dof output | availability (% OK) | failed frames flagged (%) | good frames flagged (%) |\n"
    << "|---|---|---|---|---|---|---|\n";
  std::vector<std::string> rows = cats;
  rows.push_back("");
  for (const std::string& c : rows) {
    const Pooled out = pool(results, "output", c);
    o << "| " << (c.empty() ? "**all**" : c) << " | " << num(pool(results, "lidar_pose", c).nees_normalized, 2) << " | "
      << num(pool(results, "eskf", c).nees_normalized, 2) << " | " << num(out.nees_normalized, 2) << " | "
      << pct(out.availability) << " | " << (out.integrity.failed ? pct(out.integrity.failed_flagged_share()) : std::string("-"))
      << " | " << pct(out.integrity.good_flagged_share()) << " |\n";
  }
  o << "\n## Clips\n\n"
    << "| clip | output | frame fails (%) | max lateral / longitudinal (m) / yaw (deg) | NEES/dof | failed flagged (%) | "
       "LiDAR pose fails (%) | localizer (ms/scan) | plot |\n"
    << "|---|---|---|---|---|---|---|---|---|\n";
  for (const ClipResult& r : results) {
    const ClipMetrics* m = metrics_of(r, "output");
    const ClipMetrics* l = metrics_of(r, "lidar_pose");
    if (!m) continue;
    o << "| " << r.spec.name() << " | " << (m->passed ? "pass" : "**FAIL**") << " | " << num(m->fail_percent, 2) << " | "
      << num(m->lateral.max_abs, 3) << " / " << num(m->longitudinal.max_abs, 3) << " / " << num(m->yaw.max_abs, 3) << " | "
      << num(m->nees.normalized_mean, 2) << " | "
      << (m->integrity.failed ? pct(m->integrity.failed_flagged_share()) : std::string("-")) << " | "
      << (l ? num(l->fail_percent, 2) : std::string("-")) << " | " << num(r.localizer_ms_per_scan, 1) << " | "
      << (r.plot.empty() ? std::string("-") : "[png](" + r.plot + ")") << " |\n";
  }
  return o.str();
}

std::string report_json(const std::vector<ClipResult>& results, const ReportInfo& info) {
  text::JsonWriter j;
  j.open('{');
  j.key("title").value(info.title);
  j.key("command").value(info.command);
  j.key("thresholds");
  write_thresholds(j, info.thresholds);
  j.key("totals").open('{');
  for (const std::string& topic : evaluated_topics()) {
    j.key(topic).open('{');
    j.key("all");
    pooled_json(j, pool(results, topic));
    j.key("categories").open('{');
    for (const std::string& c : categories_of(results)) {
      j.key(c);
      pooled_json(j, pool(results, topic, c));
    }
    j.close('}');
    j.close('}');
  }
  j.close('}');
  // The clips' own objects, as each clip's result.json holds them, after the totals.
  j.key("clips").open('[');
  for (const ClipResult& r : results) write_clip(j, r);
  j.close(']');
  j.close('}');
  return j.str();
}

}  // namespace milepost::evaluation::benchmark
