#include "error_plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace milepost::evaluation {
namespace {

constexpr int kWidth = 1400;
constexpr int kPanelHeight = 250;
constexpr int kLeft = 90, kRight = 30, kTop = 72, kGap = 45, kBottom = 50;
const cv::Scalar kBlack(0, 0, 0), kGrid(225, 225, 225), kCurve(180, 90, 20), kThreshold(40, 40, 220),
    kFail(0, 0, 255), kText(40, 40, 40);

struct Panel {
  const char* label;
  double threshold;
  std::vector<double> values;
  std::vector<bool> fails;
};

// 1, 2 or 5 times a power of ten, so that `span` holds about `count` steps.
double nice_step(double span, int count) {
  const double raw = span / count;
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0}) {
    if (m * p >= raw) return m * p;
  }
  return 10.0 * p;
}

std::string label(double v, double step) {
  char buf[32];
  const int digits = step >= 1.0 ? 0 : static_cast<int>(std::ceil(-std::log10(step) - 1e-9));
  std::snprintf(buf, sizeof(buf), "%.*f", digits, std::fabs(v) < step * 1e-6 ? 0.0 : v);
  return buf;
}

void dashed_line(cv::Mat& img, cv::Point a, cv::Point b, const cv::Scalar& color) {
  const int dash = 10;
  for (int x = a.x; x < b.x; x += 2 * dash) {
    cv::line(img, {x, a.y}, {std::min(x + dash, b.x), b.y}, color, 1, cv::LINE_AA);
  }
}

void put(cv::Mat& img, const std::string& text, cv::Point at, double scale = 0.45, const cv::Scalar& color = kText,
         int thickness = 1) {
  cv::putText(img, text, at, cv::FONT_HERSHEY_SIMPLEX, scale, color, thickness, cv::LINE_AA);
}

}  // namespace

void write_error_plot(const ClipReport& clip, const EvaluationConfig& config, const std::string& path) {
  const std::vector<FrameError>& frames = clip.evaluation.frames;
  const ClipMetrics& m = clip.evaluation.metrics;
  if (frames.empty()) throw std::runtime_error("no frames to plot");
  const bool by_distance = m.distance_m > 1.0;
  std::vector<double> xs;
  xs.reserve(frames.size());
  for (const FrameError& f : frames) xs.push_back(by_distance ? f.distance_m : f.time_s);
  const double x0 = xs.front();
  const double x1 = std::max(xs.back(), x0 + 1e-9);

  std::vector<Panel> panels = {{"lateral (m)", config.thresholds.lateral_m, {}, {}},
                               {"longitudinal (m)", config.thresholds.longitudinal_m, {}, {}},
                               {"yaw (deg)", config.thresholds.yaw_deg, {}, {}}};
  for (const FrameError& f : frames) {
    panels[0].values.push_back(f.lateral_m);
    panels[0].fails.push_back(f.fails_lateral);
    panels[1].values.push_back(f.longitudinal_m);
    panels[1].fails.push_back(f.fails_longitudinal);
    panels[2].values.push_back(f.yaw_rad * 180.0 / M_PI);
    panels[2].fails.push_back(f.fails_yaw);
  }

  const int height = kTop + 3 * kPanelHeight + 2 * kGap + kBottom;
  cv::Mat img(height, kWidth, CV_8UC3, cv::Scalar(255, 255, 255));
  char title[512];
  std::snprintf(title, sizeof(title), "%s: %s   %llu frames, %.2f%% failed   lateral RMSE %.3f m, longitudinal RMSE %.3f m, yaw RMSE %.3f deg",
                clip.name.c_str(), m.passed ? "PASS" : "FAIL", static_cast<unsigned long long>(m.frames),
                m.fail_percent, m.lateral.rmse, m.longitudinal.rmse, m.yaw.rmse);
  put(img, title, {kLeft, 30}, 0.55, m.passed ? kText : kFail, 1);

  const int plot_w = kWidth - kLeft - kRight;
  const double x_step = nice_step(x1 - x0, 10);
  for (size_t p = 0; p < panels.size(); ++p) {
    const Panel& panel = panels[p];
    const int top = kTop + static_cast<int>(p) * (kPanelHeight + kGap);
    const int bottom = top + kPanelHeight;
    double max_abs = 0.0;
    for (double v : panel.values) max_abs = std::max(max_abs, std::fabs(v));
    // Thresholds always in view; errors beyond three times a threshold are drawn at the edge, marked
    // with a triangle, and counted with their largest value in the panel's corner. When more than
    // a twentieth of the frames lie beyond, the axis scales to the largest error instead.
    const size_t far = static_cast<size_t>(std::count_if(panel.values.begin(), panel.values.end(),
                                                         [&](double v) { return std::fabs(v) > 3.0 * panel.threshold; }));
    const double cap = 20 * far > panel.values.size() ? 1.1 * max_abs : 3.0 * panel.threshold;
    const double range = std::max(1.5 * panel.threshold, std::min(1.1 * max_abs, cap));
    auto to_px = [&](double x, double y) {
      const double yc = std::clamp(y, -range, range);
      return cv::Point(kLeft + static_cast<int>(std::lround((x - x0) / (x1 - x0) * plot_w)),
                       top + static_cast<int>(std::lround((range - yc) / (2.0 * range) * kPanelHeight)));
    };
    const double y_step = nice_step(2.0 * range, 6);
    for (double y = -std::floor(range / y_step) * y_step; y <= range + 1e-12; y += y_step) {
      const cv::Point a = to_px(x0, y);
      cv::line(img, a, {kLeft + plot_w, a.y}, kGrid, 1);
      put(img, label(y, y_step), {kLeft - 60, a.y + 5}, 0.4);
    }
    for (double x = std::ceil(x0 / x_step) * x_step; x <= x1 + 1e-9; x += x_step) {
      const cv::Point a = to_px(x, range);
      cv::line(img, a, {a.x, bottom}, kGrid, 1);
      put(img, label(x, x_step), {a.x - 15, bottom + 16}, 0.4);
    }
    cv::line(img, to_px(x0, 0.0), to_px(x1, 0.0), cv::Scalar(160, 160, 160), 1);
    dashed_line(img, to_px(x0, panel.threshold), to_px(x1, panel.threshold), kThreshold);
    dashed_line(img, to_px(x0, -panel.threshold), to_px(x1, -panel.threshold), kThreshold);

    std::vector<cv::Point> curve;
    curve.reserve(panel.values.size());
    for (size_t i = 0; i < panel.values.size(); ++i) curve.push_back(to_px(xs[i], panel.values[i]));
    cv::polylines(img, curve, false, kCurve, 1, cv::LINE_AA);
    size_t beyond = 0;
    for (size_t i = 0; i < curve.size(); ++i) {
      if (std::fabs(panel.values[i]) > range) {
        ++beyond;
        const int dir = panel.values[i] > 0.0 ? 1 : -1;  // the tip points off the axis
        const cv::Point tip = curve[i], l(tip.x - 4, tip.y + dir * 7), r(tip.x + 4, tip.y + dir * 7);
        const std::vector<cv::Point> tri = {tip, l, r};
        cv::fillConvexPoly(img, tri, kFail, cv::LINE_AA);
        continue;
      }
      if (panel.fails[i]) cv::circle(img, curve[i], 3, kFail, cv::FILLED, cv::LINE_AA);
      // Frames failing on any axis: a tick under every panel.
      if (frames[i].fails()) cv::line(img, {curve[i].x, bottom - 6}, {curve[i].x, bottom}, kFail, 1);
    }
    cv::rectangle(img, {kLeft, top}, {kLeft + plot_w, bottom}, kBlack, 1);
    put(img, panel.label, {kLeft + 8, top + 18}, 0.5, kBlack);
    put(img, "threshold +-" + label(panel.threshold, 0.01), {kLeft + plot_w - 160, top + 18}, 0.45, kThreshold);
    if (beyond > 0) {
      put(img, std::to_string(beyond) + " frames beyond +-" + label(range, y_step / 10.0) + " (max |error| " +
                   label(max_abs, y_step / 10.0) + ")",
          {kLeft + 200, top + 18}, 0.45, kFail);
    }
  }
  // Legend.
  {
    const int y = kTop - 16;
    int x = kLeft;
    cv::line(img, {x, y - 4}, {x + 24, y - 4}, kCurve, 2, cv::LINE_AA);
    put(img, "error", {x + 30, y}, 0.42);
    x += 90;
    cv::circle(img, {x + 6, y - 4}, 3, kFail, cv::FILLED, cv::LINE_AA);
    put(img, "frame over its threshold", {x + 16, y}, 0.42);
    x += 210;
    const std::vector<cv::Point> tri = {{x + 6, y - 10}, {x + 2, y - 3}, {x + 10, y - 3}};
    cv::fillConvexPoly(img, tri, kFail, cv::LINE_AA);
    put(img, "beyond the axis", {x + 16, y}, 0.42);
    x += 150;
    dashed_line(img, {x, y - 4}, {x + 24, y - 4}, kThreshold);
    put(img, "threshold", {x + 30, y}, 0.42);
    x += 110;
    cv::line(img, {x, y - 8}, {x, y}, kFail, 1);
    put(img, "frame failing on any axis", {x + 8, y}, 0.42);
  }
  put(img, by_distance ? "distance driven (m)" : "time (s)", {kLeft + plot_w / 2 - 60, height - 12}, 0.5, kBlack);
  if (!cv::imwrite(path, img)) throw std::runtime_error("cannot write " + path);
}

}  // namespace milepost::evaluation
