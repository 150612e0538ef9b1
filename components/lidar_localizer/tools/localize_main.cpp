// milepost-localize: runs the LiDAR localizer outside the DDS graph, either on one scan file from a
// given prior (pose, covariance, status, and the marginals of the two likelihoods as a plot), or
// over the scans of a recorded drive with a ground-truth prior plus noise (errors, NEES and timing
// per drive).
#include "milepost/common/cli.hpp"
#include "milepost/common/memory.hpp"
#include "milepost/common/text.hpp"
#include "milepost/common/config.hpp"
#include "milepost/lidar_localizer/drive_evaluation.hpp"
#include "milepost/lidar_localizer/localizer.hpp"
#include "milepost/lidar_localizer/tile_source.hpp"
#include "milepost/mapping/point_cloud_file.hpp"

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

namespace milepost {
namespace {

namespace fs = std::filesystem;
using namespace lidar_localizer;
using text::fixed;
using text::json_number;

constexpr const char* kProgram = "milepost-localize";
constexpr double kDeg = M_PI / 180.0;

// A file the user named that cannot be used (unreadable scan, not a map directory): bad input,
// reported like a bad command line but without pointing at --help.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

std::vector<double> parse_list(const std::string& text, size_t n, const std::string& what) {
  std::vector<double> v;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    try {
      size_t used = 0;
      v.push_back(std::stod(item, &used));
      if (used != item.size()) throw std::invalid_argument(item);
    } catch (const std::exception&) {
      throw cli::UsageError(what + ": '" + item + "' is not a number");
    }
    if (!std::isfinite(v.back())) throw cli::UsageError(what + ": '" + item + "' is not a finite number");
  }
  if (v.size() != n) {
    throw cli::UsageError(what + ": expected " + std::to_string(n) + " comma-separated numbers, got '" + text + "'");
  }
  return v;
}

// ---------------------------------------------------------------------------------------------
// The marginal distributions as a picture: one panel per axis (longitudinal, lateral, yaw), the
// NDT-only, intensity-only and fused marginals over the grid's offsets in each, like the case-study
// figure of the paper.

struct Series {
  const char* name;
  const Distribution* d;
  cv::Scalar color;  // BGR
};

// Tick values over [lo, hi]: steps of 1, 2 or 5 times a power of ten, about `target` of them.
std::vector<double> ticks(double lo, double hi, int target) {
  std::vector<double> out;
  if (!(hi > lo)) {
    out.push_back(lo);
    return out;
  }
  const double raw = (hi - lo) / target;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = mag;
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    if (m * mag >= raw) {
      step = m * mag;
      break;
    }
  }
  for (double t = std::ceil(lo / step - 1e-9) * step; t <= hi + 1e-9 * step; t += step) out.push_back(std::abs(t) < 1e-12 ? 0.0 : t);
  return out;
}

std::string tick_label(double v, double step) {
  const int digits = step >= 1.0 ? 0 : static_cast<int>(std::ceil(-std::log10(step) - 1e-9));
  return fixed(v, digits);
}

void put_text(cv::Mat& img, const std::string& text, cv::Point at, double scale, const cv::Scalar& color,
              bool centered = false, bool right = false) {
  int base = 0;
  const cv::Size sz = cv::getTextSize(text, cv::FONT_HERSHEY_SIMPLEX, scale, 1, &base);
  if (centered) at.x -= sz.width / 2;
  if (right) at.x -= sz.width;
  cv::putText(img, text, at, cv::FONT_HERSHEY_SIMPLEX, scale, color, 1, cv::LINE_AA);
}

// One panel: `offsets` along x, each series' pdf (same length) along y.
void draw_panel(cv::Mat& img, const cv::Rect& area, const std::string& title, const std::string& xlabel,
                const std::vector<double>& offsets, const std::vector<Series>& series,
                const std::vector<std::vector<float>>& pdfs, const std::vector<double>& means) {
  const cv::Scalar black(0, 0, 0), grey(200, 200, 200);
  const int left = area.x + 70, right = area.x + area.width - 20, top = area.y + 40, bottom = area.y + area.height - 60;
  double x_lo = offsets.front(), x_hi = offsets.back();
  if (!(x_hi > x_lo)) {  // a single hypothesis along this axis
    x_lo -= 1.0;
    x_hi += 1.0;
  }
  double y_hi = 0.0;
  for (const auto& p : pdfs) {
    for (float v : p) y_hi = std::max(y_hi, static_cast<double>(v));
  }
  y_hi = y_hi > 0.0 ? 1.08 * y_hi : 1.0;
  auto px = [&](double x) { return static_cast<int>(std::lround(left + (x - x_lo) / (x_hi - x_lo) * (right - left))); };
  auto py = [&](double y) { return static_cast<int>(std::lround(bottom - y / y_hi * (bottom - top))); };

  const std::vector<double> xt = ticks(x_lo, x_hi, 6), yt = ticks(0.0, y_hi, 5);
  const double xstep = xt.size() > 1 ? xt[1] - xt[0] : 1.0, ystep = yt.size() > 1 ? yt[1] - yt[0] : 1.0;
  for (double t : xt) {
    cv::line(img, {px(t), top}, {px(t), bottom}, grey, 1);
    put_text(img, tick_label(t, xstep), {px(t), bottom + 20}, 0.45, black, true);
  }
  for (double t : yt) {
    cv::line(img, {left, py(t)}, {right, py(t)}, grey, 1);
    put_text(img, tick_label(t, ystep), {left - 6, py(t) + 5}, 0.45, black, false, true);
  }
  if (x_lo < 0.0 && x_hi > 0.0) cv::line(img, {px(0.0), top}, {px(0.0), bottom}, cv::Scalar(120, 120, 120), 1);
  cv::rectangle(img, {left, top}, {right, bottom}, black, 1);
  put_text(img, title, {(left + right) / 2, area.y + 25}, 0.6, black, true);
  put_text(img, xlabel, {(left + right) / 2, bottom + 45}, 0.5, black, true);
  // The y label, written sideways.
  {
    const std::string label = "probability";
    int base = 0;
    const cv::Size sz = cv::getTextSize(label, cv::FONT_HERSHEY_SIMPLEX, 0.5, 1, &base);
    cv::Mat strip(sz.height + base + 4, sz.width + 4, CV_8UC3, cv::Scalar(255, 255, 255));
    cv::putText(strip, label, {2, sz.height + 1}, cv::FONT_HERSHEY_SIMPLEX, 0.5, black, 1, cv::LINE_AA);
    cv::Mat turned;
    cv::rotate(strip, turned, cv::ROTATE_90_COUNTERCLOCKWISE);
    const int x0 = area.x + 4, y0 = (top + bottom) / 2 - turned.rows / 2;
    if (x0 + turned.cols <= img.cols && y0 >= 0 && y0 + turned.rows <= img.rows) turned.copyTo(img(cv::Rect(x0, y0, turned.cols, turned.rows)));
  }
  for (size_t s = 0; s < series.size(); ++s) {
    const auto& p = pdfs[s];
    std::vector<cv::Point> line;
    for (size_t i = 0; i < p.size() && i < offsets.size(); ++i) line.push_back({px(offsets[i]), py(p[i])});
    cv::polylines(img, line, false, series[s].color, 2, cv::LINE_AA);
    for (const auto& q : line) cv::circle(img, q, 3, series[s].color, cv::FILLED, cv::LINE_AA);
    // The distribution's mean, as a tick under the axis.
    if (std::isfinite(means[s]) && means[s] >= x_lo && means[s] <= x_hi) {
      cv::line(img, {px(means[s]), bottom - 12}, {px(means[s]), bottom}, series[s].color, 3);
    }
  }
}

void write_plot(const std::string& path, const LocalizationResult& r, const std::string& title) {
  const PoseGrid& g = *r.grid;
  const std::vector<Series> series = {{"NDT only", &r.posterior.ndt, cv::Scalar(200, 110, 30)},
                                      {"intensity only", &r.posterior.intensity, cv::Scalar(30, 140, 240)},
                                      {"fused", &r.posterior.fused, cv::Scalar(40, 40, 40)}};
  std::vector<double> lon, lat, yaw;
  for (int a = 0; a < g.n_lon(); ++a) lon.push_back(g.lon_offset(a));
  for (int b = 0; b < g.n_lat(); ++b) lat.push_back(g.lat_offset(b));
  for (int k = 0; k < g.n_yaw(); ++k) yaw.push_back(g.yaw_offset(k) / kDeg);

  const int panel_w = 520, panel_h = 420, header = 50, legend = 40;
  cv::Mat img(header + panel_h + legend, 3 * panel_w, CV_8UC3, cv::Scalar(255, 255, 255));
  put_text(img, title, {img.cols / 2, 32}, 0.65, cv::Scalar(0, 0, 0), true);
  struct Axis {
    const char* title;
    const char* xlabel;
    const std::vector<double>* offsets;
    int component;  // of Distribution::mean
    double scale;
  };
  const Axis axes[3] = {{"longitudinal", "offset from the prior along the body x axis [m]", &lon, 0, 1.0},
                        {"lateral", "offset from the prior along the body y axis [m]", &lat, 1, 1.0},
                        {"yaw", "yaw offset from the prior [deg]", &yaw, 2, 1.0 / kDeg}};
  for (int i = 0; i < 3; ++i) {
    std::vector<std::vector<float>> pdfs;
    std::vector<double> means;
    for (const auto& s : series) {
      pdfs.push_back(i == 0 ? s.d->lon_pdf : i == 1 ? s.d->lat_pdf : s.d->yaw_pdf);
      means.push_back(s.d->mean(axes[i].component) * axes[i].scale);
    }
    draw_panel(img, cv::Rect(i * panel_w, header, panel_w, panel_h), axes[i].title, axes[i].xlabel, *axes[i].offsets,
               series, pdfs, means);
  }
  // Legend across the bottom.
  int x = 80;
  const int y = header + panel_h + legend / 2;
  for (const auto& s : series) {
    cv::line(img, {x, y - 4}, {x + 40, y - 4}, s.color, 2, cv::LINE_AA);
    cv::circle(img, {x + 20, y - 4}, 3, s.color, cv::FILLED, cv::LINE_AA);
    put_text(img, s.name, {x + 50, y + 1}, 0.5, cv::Scalar(0, 0, 0));
    x += 230;
  }
  put_text(img, "ticks under an axis: the means", {x, y + 1}, 0.45, cv::Scalar(90, 90, 90));
  bool ok = false;
  try {
    ok = cv::imwrite(path, img);
  } catch (const cv::Exception&) {
    ok = false;
  }
  if (!ok) throw InputError("cannot write the plot " + path);
}

// ---------------------------------------------------------------------------------------------

RawScan read_scan(const std::string& path) {
  mapping::PointCloudData d;
  try {
    d = mapping::read_point_cloud_file(path);
  } catch (const std::exception& e) {
    throw InputError(std::string("--scan: ") + e.what());
  }
  RawScan scan;
  scan.points.reserve(d.size());
  for (size_t i = 0; i < d.size(); ++i) {
    scan.points.push_back(static_cast<float>(d.x[i]), static_cast<float>(d.y[i]), static_cast<float>(d.z[i]),
                          d.has_intensity ? d.intensity[i] : 0.0f);
  }
  // A point-cloud file carries no per-point times: the points are taken as already at the scan time.
  scan.deskewed = true;
  return scan;
}

void print_scan_result(const LocalizationResult& r, const Prior& prior, const std::string& scan_path,
                       const std::string& mode) {
  const PreprocessStats& pp = r.preprocess;
  std::cout << "scan " << scan_path << ": " << r.input_points << " points, " << pp.kept << " kept (" << pp.cropped
            << " outside the crop window, " << pp.ego << " in the ego box, " << pp.non_finite << " non-finite); "
            << r.counts.ndt << " NDT + " << r.counts.intensity << " intensity points used\n"
            << "mode " << mode << ": status " << status_name(r.status) << ", reason " << reason_name(r.reason) << "\n"
            << "pose   x " << fixed(r.position.x(), 4) << " m, y " << fixed(r.position.y(), 4) << " m, z "
            << fixed(r.position.z(), 4) << " m, roll " << fixed(r.roll / kDeg, 4) << " deg, pitch "
            << fixed(r.pitch / kDeg, 4) << " deg, yaw " << fixed(r.yaw / kDeg, 4) << " deg\n";
  const Eigen::Vector3d d = r.position - prior.position;
  const double c = std::cos(prior.yaw), s = std::sin(prior.yaw);
  std::cout << "change from the prior: longitudinal " << fixed(c * d.x() + s * d.y(), 4) << " m, lateral "
            << fixed(-s * d.x() + c * d.y(), 4) << " m, z " << fixed(d.z(), 4) << " m, yaw "
            << fixed(std::remainder(r.yaw - prior.yaw, 2.0 * M_PI) / kDeg, 4) << " deg\n";
  std::cout << "covariance (right perturbation at the pose; order x y z roll pitch yaw; m, rad):\n";
  for (int i = 0; i < 6; ++i) {
    std::cout << " ";
    for (int j = 0; j < 6; ++j) {
      char buf[32];
      std::snprintf(buf, sizeof buf, " %11.4e", r.covariance(i, j));
      std::cout << buf;
    }
    std::cout << "\n";
  }
  std::cout << "standard deviations: x " << fixed(std::sqrt(r.covariance(0, 0)), 4) << " m, y "
            << fixed(std::sqrt(r.covariance(1, 1)), 4) << " m, z " << fixed(std::sqrt(r.covariance(2, 2)), 4)
            << " m, roll " << fixed(std::sqrt(r.covariance(3, 3)) / kDeg, 4) << " deg, pitch "
            << fixed(std::sqrt(r.covariance(4, 4)) / kDeg, 4) << " deg, yaw "
            << fixed(std::sqrt(r.covariance(5, 5)) / kDeg, 4) << " deg\n";
  for (const auto& [name, dist] : {std::pair<const char*, const Distribution*>{"NDT only", &r.posterior.ndt},
                                   {"intensity only", &r.posterior.intensity}, {"fused", &r.posterior.fused}}) {
    if (dist->p.empty()) continue;
    std::cout << "  " << name << ": mean offset longitudinal " << fixed(dist->mean.x(), 4) << " m, lateral "
              << fixed(dist->mean.y(), 4) << " m, yaw " << fixed(dist->mean.z() / kDeg, 4) << " deg; peak "
              << fixed(dist->peak_probability, 4) << (dist->flat ? ", flat" : "")
              << (dist->multi_modal ? ", multi-modal" : "") << "\n";
  }
  const StageTimes& t = r.times;
  std::cout << "time: preprocess " << fixed(t.preprocess_ms, 1) << " ms, map window " << fixed(t.map_ms, 1)
            << " ms, optimization " << fixed(t.optimization_ms, 1) << " ms, pose sampling " << fixed(t.sampling_ms, 1)
            << " ms, posterior " << fixed(t.posterior_ms, 1) << " ms, total " << fixed(t.total_ms, 1) << " ms\n";
}

void print_scan_json(const LocalizationResult& r, const std::string& mode) {
  std::ostringstream o;
  o << "{\"x_m\": " << json_number(r.position.x()) << ", \"y_m\": " << json_number(r.position.y())
    << ", \"z_m\": " << json_number(r.position.z()) << ", \"roll_deg\": " << json_number(r.roll / kDeg)
    << ", \"pitch_deg\": " << json_number(r.pitch / kDeg) << ", \"yaw_deg\": " << json_number(r.yaw / kDeg)
    << ", \"covariance\": [";
  for (int i = 0; i < 36; ++i) o << (i ? ", " : "") << json_number(r.covariance(i / 6, i % 6));
  o << "], \"covariance_units\": \"m, rad\", \"status\": \"" << status_name(r.status) << "\", \"reason\": \""
    << reason_name(r.reason) << "\", \"mode\": \"" << mode << "\", \"points\": {\"input\": " << r.input_points
    << ", \"kept\": " << r.preprocess.kept << ", \"ndt\": " << r.counts.ndt << ", \"intensity\": " << r.counts.intensity
    << "}, \"refined\": " << (r.refined ? "true" : "false")
    << ", \"timing\": {\"preprocess_ms\": " << json_number(r.times.preprocess_ms)
    << ", \"map_ms\": " << json_number(r.times.map_ms) << ", \"optimization_ms\": " << json_number(r.times.optimization_ms)
    << ", \"sampling_ms\": " << json_number(r.times.sampling_ms) << ", \"posterior_ms\": " << json_number(r.times.posterior_ms)
    << ", \"refinement_ms\": " << json_number(r.times.refinement_ms) << ", \"total_ms\": " << json_number(r.times.total_ms)
    << "}}\n";
  std::cout << o.str();
}

int run_scan(const cli::ArgParser& args, const LocalizerConfig& config) {
  const std::string map = args.get("map");
  const std::string scan_path = args.get("scan");
  if (!args.get_optional("prior")) throw cli::UsageError("--scan needs --prior x,y,z,roll,pitch,yaw");
  const std::vector<double> p = parse_list(args.get("prior"), 6, "--prior");
  const auto plot = args.get_optional("plot");
  if (plot && fs::path(*plot).extension() != ".png") throw cli::UsageError("--plot: the file must end in .png, got '" + *plot + "'");
  const long long seed = args.get_int("seed");
  if (seed < 0) throw cli::UsageError("--seed: must be >= 0");

  Prior prior;
  prior.position = Eigen::Vector3d(p[0], p[1], p[2]);
  prior.roll = p[3] * kDeg;
  prior.pitch = p[4] * kDeg;
  prior.yaw = std::remainder(p[5] * kDeg, 2.0 * M_PI);

  std::unique_ptr<DirectoryTileSource> tiles;
  try {
    tiles = std::make_unique<DirectoryTileSource>(map);
  } catch (const std::exception& e) {
    throw InputError(std::string("--map: ") + e.what());
  }
  RawScan scan = read_scan(scan_path);
  LidarLocalizer localizer(config, tiles->grid(), *tiles);
  LocalizationResult r;
  try {
    r = localizer.localize(std::move(scan), prior, static_cast<uint64_t>(seed));
  } catch (const std::runtime_error& e) {  // a tile that cannot be read (CRC, missing file)
    throw InputError(std::string("--map: ") + e.what());
  }

  if (args.has("json")) {
    print_scan_json(r, config.mode);
  } else {
    print_scan_result(r, prior, scan_path, config.mode);
  }
  if (plot) {
    write_plot(*plot, r,
               fs::path(scan_path).filename().string() + ": marginal distributions (mode " + config.mode + ", status " +
                   status_name(r.status) + ")");
    if (!args.has("json")) std::cout << "wrote " << *plot << "\n";
  }
  return 0;
}

int run_drive(const cli::ArgParser& args, const LocalizerConfig& config) {
  const std::string map = args.get("map");
  const std::string drive = args.get("drive");
  DriveEvaluationOptions options;
  const auto noise = parse_list(args.get("noise"), 3, "--noise");
  options.noise.longitudinal_m = noise[0];
  options.noise.lateral_m = noise[1];
  options.noise.yaw_deg = noise[2];
  options.noise.seed = static_cast<uint64_t>(args.get_int("seed"));
  options.max_scans = static_cast<size_t>(args.get_int("scans"));
  options.stride = static_cast<size_t>(std::max<long long>(1, args.get_int("stride")));
  options.start = args.has("start");

  std::ofstream csv;
  if (auto path = args.get_optional("csv")) {
    csv.open(*path);
    if (!csv) throw InputError("--csv: cannot write " + *path);
    csv << "stamp_ns,longitudinal_m,lateral_m,vertical_m,yaw_deg,prior_longitudinal_m,prior_lateral_m,prior_yaw_deg,"
           "nees,std_longitudinal_m,std_lateral_m,std_yaw_deg,status,reason,total_ms,sampling_ms,optimization_ms,roll_deg,pitch_deg\n";
  }
  size_t n = 0;
  const auto plot = args.get_optional("plot");
  if (plot && fs::path(*plot).extension() != ".png") throw cli::UsageError("--plot: the file must end in .png, got '" + *plot + "'");
  const size_t plot_scan = static_cast<size_t>(std::max<long long>(0, args.get_int("plot-scan")));
  const auto frames = evaluate_drive(drive, map, config, options, [&](const FrameError& f, const LocalizationResult& r) {
    if (plot && n == plot_scan) {
      write_plot(*plot, r,
                 fs::path(drive).parent_path().filename().string() + " scan " + std::to_string(plot_scan) + ", " + config.mode);
      if (!args.has("json")) std::cerr << "wrote " << *plot << "\n";
    }
    ++n;
    if (csv.is_open()) {
      csv << f.stamp_ns << ',' << f.longitudinal_m << ',' << f.lateral_m << ',' << f.vertical_m << ',' << f.yaw_rad * 180.0 / M_PI << ','
          << f.prior_longitudinal << ',' << f.prior_lateral << ',' << f.prior_yaw * 180.0 / M_PI << ',' << f.nees << ',' << f.std_longitudinal << ','
          << f.std_lateral << ',' << f.std_yaw * 180.0 / M_PI << ',' << status_name(f.status) << ',' << reason_name(f.reason) << ',' << f.times.total_ms << ',' << f.times.sampling_ms
          << ',' << f.times.optimization_ms << ',' << f.roll * 180.0 / M_PI << ',' << f.pitch * 180.0 / M_PI << '\n';
    }
    if (!args.has("json") && n % 20 == 0) std::cerr << "localized " << n << " scans\n";
  });
  const DriveSummary s = summarize(frames);
  if (args.has("json")) {
    std::cout << "{\"frames\": " << s.frames << ", \"mode\": \"" << config.mode << "\", \"lateral_rmse_m\": " << s.lateral_rmse
              << ", \"longitudinal_rmse_m\": " << s.longitudinal_rmse << ", \"yaw_rmse_deg\": " << s.yaw_rmse_deg
              << ", \"lateral_max_m\": " << s.lateral_max << ", \"longitudinal_max_m\": " << s.longitudinal_max
              << ", \"yaw_max_deg\": " << s.yaw_max_deg << ", \"vertical_rmse_m\": " << s.vertical_rmse
              << ", \"roll_rmse_deg\": " << s.roll_rmse_deg << ", \"pitch_rmse_deg\": " << s.pitch_rmse_deg
              << ", \"failed_share\": " << s.failed_share << ", \"unflagged_failed_share\": " << s.unflagged_failed_share
              << ", \"nees_mean\": " << s.nees_mean << ", \"nees_ok_mean\": " << s.nees_ok_mean << ", \"nees_longitudinal\": " << s.nees_longitudinal
              << ", \"nees_lateral\": " << s.nees_lateral << ", \"nees_yaw\": " << s.nees_yaw << ", \"ok\": " << s.ok << ", \"degraded\": " << s.degraded
              << ", \"lost\": " << s.lost << ", \"total_ms_median\": " << s.total_ms_median
              << ", \"total_ms_p99\": " << s.total_ms_p99 << "}\n";
  } else {
    std::cout << "mode " << config.mode << ", " << s.frames << " scans\n"
              << "  lateral      RMSE " << fixed(s.lateral_rmse, 3) << " m   max " << fixed(s.lateral_max, 3) << " m\n"
              << "  longitudinal RMSE " << fixed(s.longitudinal_rmse, 3) << " m   max " << fixed(s.longitudinal_max, 3) << " m\n"
              << "  yaw          RMSE " << fixed(s.yaw_rmse_deg, 3) << " deg max " << fixed(s.yaw_max_deg, 3) << " deg\n"
              << "  height RMSE " << fixed(s.vertical_rmse, 3) << " m, roll " << fixed(s.roll_rmse_deg, 3) << " deg, pitch "
              << fixed(s.pitch_rmse_deg, 3) << " deg (the initial optimization)\n"
              << "  frames over the thresholds " << fixed(100.0 * s.failed_share, 1) << " %, of all frames "
              << fixed(100.0 * s.unflagged_failed_share, 1) << " % with status OK and the error beyond 3 reported sigma\n"
              << "  NEES (x, y, yaw) mean " << fixed(s.nees_mean, 2) << " (3 when the covariance is honest); per axis longitudinal "
              << fixed(s.nees_longitudinal, 2) << ", lateral " << fixed(s.nees_lateral, 2) << ", yaw " << fixed(s.nees_yaw, 2)
              << " (1 each); over the OK frames " << fixed(s.nees_ok_mean, 2) << "\n"
              << "  status OK " << s.ok << ", DEGRADED " << s.degraded << ", LOST " << s.lost << "\n"
              << "  time per scan median " << fixed(s.total_ms_median, 1) << " ms, p99 " << fixed(s.total_ms_p99, 1) << " ms\n";
  }
  return 0;
}

int run(int argc, char** argv) {
  cli::ArgParser args(kProgram,
                      "Localize LiDAR scans against a map with the dual-likelihood LiDAR localizer.\n"
                      "With --scan, one scan file (PCD or PLY, body frame, already deskewed: a file has no "
                      "per-point times) is localized once from --prior; the pose, its 6x6 covariance, the status "
                      "and its reason are printed, and --plot draws the NDT-only, intensity-only and fused marginal "
                      "distributions over the hypothesis grid.\n"
                      "With --drive, every scan of a recording is localized from its ground-truth pose plus seeded "
                      "noise (the prior an ESKF would give), and the errors are reported with the thresholds of the "
                      "benchmark (lateral 0.20 m, longitudinal 0.50 m, yaw 0.30 deg).");
  args.option("map", "DIR", "map directory (milepost-map build or import)")
      .option("scan", "FILE", "one scan, .pcd or .ply, in the body frame (x forward, y left, z up)")
      .option("prior", "X,Y,Z,ROLL,PITCH,YAW",
              "with --scan: the prior pose in the map's frame; position in m, angles in DEGREES "
              "(R = Rz(yaw) Ry(pitch) Rx(roll), yaw counter-clockwise from the map's x axis)")
      .option("plot", "FILE.png", "draw the longitudinal, lateral and yaw marginal distributions (with --drive: of scan --plot-scan)")
      .option("plot-scan", "K", "with --drive and --plot: the localized scan to draw, from 0", "0")
      .option("drive", "FILE.mcap", "a recorded drive with /sensors/lidar/points and /ground_truth/pose")
      .option("mode", "M", "fused, ndt-only or intensity-only (overrides the config)")
      .option("config", "FILE.yaml", "localizer configuration (see --describe)")
      .option("set", "KEY=VALUE", "override one configuration key (repeatable)", std::nullopt, true)
      .option("noise", "LON,LAT,YAW", "with --drive: prior noise standard deviations: m, m, deg; also the uncertainty the prior reports, so the search window widens with them as with an ESKF's", "0.3,0.2,0.2")
      .option("seed", "N", "with --drive: seed of the prior noise; with --scan: the scan's sampler seed", "7")
      .option("scans", "N", "with --drive: localize at most N scans (0 = all)", "0")
      .option("stride", "N", "with --drive: use every N-th scan", "1")
      .option("csv", "FILE", "with --drive: write one line per scan (errors, NEES, status, timing)")
      .flag("start", "with --drive: localize every scan as a start from GNSS (the wide search, weighed by the prior's "
                     "noise; e.g. --noise 1,1,2)")
      .flag("json", "print the result as one JSON object (--scan: x_m y_m z_m, roll_deg pitch_deg yaw_deg, covariance "
                    "as 36 numbers row-major in the order x y z roll pitch yaw, in covariance_units (m and rad); "
                    "status, reason, mode, refined (below the grid step), timing in ms)")
      .flag("describe", "print every configuration key with its value and exit")
      .epilog("examples:\n"
              "  milepost-localize --map maps/street --scan scan.pcd --prior 0.3,0.1,0,0,0,-0.3 --plot marginals.png\n"
              "  milepost-localize --map build/demo/map --drive build/demo/clip/test.mcap --scans 50");
  if (!args.parse(argc, argv)) return 0;
  keep_large_blocks_in_heap();  // the node's allocation policy (Node does this): the same timings

  std::vector<std::string> overrides = args.get_all("set");
  if (auto m = args.get_optional("mode")) overrides.push_back("mode=" + *m);
  const auto config = config::load<LocalizerConfig>(args.get_optional("config").value_or(""), overrides);
  if (args.has("describe")) {
    for (const auto& line : config::describe(config)) std::cout << line << "\n";
    return 0;
  }
  const bool scan = args.get_optional("scan").has_value(), drive = args.get_optional("drive").has_value();
  if (scan == drive) throw cli::UsageError(scan ? "give either --scan or --drive, not both" : "give --scan or --drive");
  if (!scan) {
    for (const char* only_scan : {"prior"}) {
      if (args.get_optional(only_scan)) throw cli::UsageError(std::string("--") + only_scan + " goes with --scan");
    }
  }
  try {
    return scan ? run_scan(args, config) : run_drive(args, config);
  } catch (const InputError& e) {
    std::cerr << kProgram << ": " << e.what() << "\n";
    return 2;
  }
}

}  // namespace
}  // namespace milepost

int main(int argc, char** argv) {
  return milepost::cli::run_main(milepost::kProgram, [&] { return milepost::run(argc, argv); });
}
