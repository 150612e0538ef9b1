// milepost-map render: the intensity layer and the elevation layer of a map, top-down, as one PNG.
#include "map_render.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <iostream>
#include <limits>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "milepost/common/cli.hpp"
#include "milepost/common/text.hpp"
#include "milepost/mapping/manifest.hpp"
#include "milepost/mapping/tile_format.hpp"

namespace milepost::map_tool {
namespace {

namespace fs = std::filesystem;
using namespace mapping;
using text::fixed;

// Pixels [c0, c1) x [r0, r1) covered by a square of the world, clipped to the picture; the picture's
// row 0 is its north edge.
struct PixelBox {
  int c0, c1, r0, r1;
};

}  // namespace

int cmd_render(const std::vector<std::string>& argv) {
  cli::ArgParser args(std::string(kProgram) + " render",
                      "Draw a map top-down: the intensity layer (cell means, square-root stretch, grey) and the "
                      "elevation layer (highest NDT voxel mean per pixel, colour map), stacked along the map's "
                      "shorter side.");
  args.positional("DIR", "the map directory")
      .option("out", "FILE.png", "the picture to write")
      .option("resolution", "M", "pixel size, m", "0.25");
  if (!args.parse(argv)) return 0;
  const std::string dir = args.positionals()[0];
  const std::string out = args.get("out");
  const double res = args.get_double("resolution");
  if (!(res > 0.0) || !std::isfinite(res)) throw cli::UsageError("--resolution: must be positive");

  const MapManifest m = read_manifest(dir);
  if (m.tiles.empty()) throw std::runtime_error(dir + ": the map has no tiles");
  int32_t xmin = std::numeric_limits<int32_t>::max(), ymin = xmin;
  int32_t xmax = std::numeric_limits<int32_t>::min(), ymax = xmax;
  for (const auto& t : m.tiles) {
    xmin = std::min(xmin, t.index.x);
    xmax = std::max(xmax, t.index.x);
    ymin = std::min(ymin, t.index.y);
    ymax = std::max(ymax, t.index.y);
  }
  // Picture coordinates relative to the south-west corner of the map's extent, so UTM-sized
  // numbers never reach a float.
  const double e0 = xmin * m.tile_size, n1 = (ymax + 1) * m.tile_size;
  const double width_m = (xmax + 1 - xmin) * m.tile_size, height_m = (ymax + 1 - ymin) * m.tile_size;
  const double w_px = std::ceil(width_m / res), h_px = std::ceil(height_m / res);
  if (w_px * h_px > 2.0e8) {
    throw cli::UsageError("--resolution: " + fixed(res, 3) + " m gives a " + fixed(w_px, 0) + " x " +
                          fixed(h_px, 0) + " picture; use a coarser resolution");
  }
  const int w = static_cast<int>(w_px), h = static_cast<int>(h_px);
  auto box = [&](double east, double north, double size) {
    PixelBox b;
    b.c0 = std::clamp(static_cast<int>(std::floor((east - e0) / res)), 0, w - 1);
    b.c1 = std::clamp(static_cast<int>(std::ceil((east + size - e0) / res)), b.c0 + 1, w);
    b.r0 = std::clamp(static_cast<int>(std::floor((n1 - north - size) / res)), 0, h - 1);
    b.r1 = std::clamp(static_cast<int>(std::ceil((n1 - north) / res)), b.r0 + 1, h);
    return b;
  };

  cv::Mat i_sum(h, w, CV_64F, cv::Scalar(0)), i_weight(h, w, CV_64F, cv::Scalar(0));
  cv::Mat z_top(h, w, CV_64F, cv::Scalar(-std::numeric_limits<double>::infinity()));
  for (const auto& entry : m.tiles) {
    const Tile tile = read_map_tile(dir, m, entry);
    const Eigen::Vector3d& o = tile.info.origin;
    const double cs = tile.info.intensity.cell_size, vs = tile.info.ndt.voxel_size;
    for (const auto& c : tile.cells) {
      const PixelBox b = box(o.x() + c.index.x * cs, o.y() + c.index.y * cs, cs);
      for (int r = b.r0; r < b.r1; ++r) {
        for (int col = b.c0; col < b.c1; ++col) {
          i_sum.at<double>(r, col) += c.mean() * c.count;
          i_weight.at<double>(r, col) += c.count;
        }
      }
    }
    for (const auto& v : tile.voxels) {
      const double z = o.z() + v.mean.z();
      const PixelBox b = box(o.x() + v.index.x * vs, o.y() + v.index.y * vs, vs);
      for (int r = b.r0; r < b.r1; ++r) {
        for (int col = b.c0; col < b.c1; ++col) z_top.at<double>(r, col) = std::max(z_top.at<double>(r, col), z);
      }
    }
  }

  // Intensity: square-root stretch of the cell mean up to the 99th percentile, so a few bright
  // markings do not leave the pavement black.
  std::vector<double> means, heights;
  for (int r = 0; r < h; ++r) {
    for (int c = 0; c < w; ++c) {
      if (i_weight.at<double>(r, c) > 0) means.push_back(i_sum.at<double>(r, c) / i_weight.at<double>(r, c));
      if (std::isfinite(z_top.at<double>(r, c))) heights.push_back(z_top.at<double>(r, c));
    }
  }
  // Reorders v (the k-th smallest value does not depend on the order).
  auto percentile = [](std::vector<double>& v, double q) {
    if (v.empty()) return 0.0;
    const size_t k = std::min(v.size() - 1, static_cast<size_t>(q * static_cast<double>(v.size() - 1)));
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
    return v[k];
  };
  const double i_top = std::max(percentile(means, 0.99), 1e-6);
  const double z_lo = percentile(heights, 0.01), z_hi = std::max(percentile(heights, 0.99), z_lo + 1e-3);

  cv::Mat gray(h, w, CV_8U, cv::Scalar(0)), elev8(h, w, CV_8U, cv::Scalar(0)), known(h, w, CV_8U, cv::Scalar(0));
  for (int r = 0; r < h; ++r) {
    for (int c = 0; c < w; ++c) {
      if (i_weight.at<double>(r, c) > 0) {
        const double v = std::sqrt(std::clamp(i_sum.at<double>(r, c) / i_weight.at<double>(r, c) / i_top, 0.0, 1.0));
        gray.at<uint8_t>(r, c) = static_cast<uint8_t>(std::lround(v * 255.0));
      }
      const double z = z_top.at<double>(r, c);
      if (std::isfinite(z)) {
        elev8.at<uint8_t>(r, c) = static_cast<uint8_t>(std::lround(std::clamp((z - z_lo) / (z_hi - z_lo), 0.0, 1.0) * 255.0));
        known.at<uint8_t>(r, c) = 255;
      }
    }
  }
  cv::Mat intensity, elevation;
  cv::cvtColor(gray, intensity, cv::COLOR_GRAY2BGR);
  cv::applyColorMap(elev8, elevation, cv::COLORMAP_TURBO);
  elevation.setTo(cv::Scalar(0, 0, 0), known == 0);

  cv::Mat picture;
  const cv::Mat separator = w >= h ? cv::Mat(4, w, CV_8UC3, cv::Scalar(255, 255, 255))
                                   : cv::Mat(h, 4, CV_8UC3, cv::Scalar(255, 255, 255));
  if (w >= h) {
    cv::vconcat(std::vector<cv::Mat>{intensity, separator, elevation}, picture);
  } else {
    cv::hconcat(std::vector<cv::Mat>{intensity, separator, elevation}, picture);
  }
  // Below the layers: a title, a scale bar and one colour bar per layer, with their ranges.
  {
    const int fw = std::max(picture.cols, 900), fh = 110;
    cv::Mat footer(fh, fw, CV_8UC3, cv::Scalar(255, 255, 255));
    const cv::Scalar ink(0, 0, 0);
    auto put = [&](const std::string& t, int x, int y) {
      cv::putText(footer, t, {x, y}, cv::FONT_HERSHEY_SIMPLEX, 0.45, ink, 1, cv::LINE_AA);
    };
    put(fs::path(dir).filename().string() + ": intensity layer " + std::string(w >= h ? "(top)" : "(left)") +
            ", elevation layer " + (w >= h ? "(bottom)" : "(right)") + ", north up, " + fixed(res, 3) + " m per pixel",
        10, 20);
    // Scale bar: the longest 1-2-5 length within a quarter of the picture.
    double bar_m = 1.0;
    for (double step : {1.0, 2.0, 5.0, 10.0, 20.0, 50.0, 100.0, 200.0, 500.0, 1000.0, 2000.0, 5000.0}) {
      if (step / res <= 0.25 * picture.cols) bar_m = step;
    }
    const int bar_px = static_cast<int>(std::lround(bar_m / res));
    cv::rectangle(footer, {10, 45}, {10 + bar_px, 53}, ink, cv::FILLED);
    put(fixed(bar_m, 0) + " m", 10, 75);
    auto colour_bar = [&](int x, const std::string& name, const std::string& lo, const std::string& hi, bool turbo) {
      cv::Mat ramp(1, 256, CV_8U);
      for (int i = 0; i < 256; ++i) ramp.at<uint8_t>(0, i) = static_cast<uint8_t>(i);
      cv::Mat colours;
      if (turbo) {
        cv::applyColorMap(ramp, colours, cv::COLORMAP_TURBO);
      } else {
        cv::cvtColor(ramp, colours, cv::COLOR_GRAY2BGR);
      }
      cv::Mat scaled;
      cv::resize(colours, scaled, {256, 14}, 0, 0, cv::INTER_NEAREST);
      scaled.copyTo(footer(cv::Rect(x, 42, 256, 14)));
      cv::rectangle(footer, {x, 42}, {x + 255, 55}, ink, 1);
      put(lo, x, 75);
      put(hi, x + 256 - 8 * static_cast<int>(hi.size()), 75);
      put(name, x, 97);
    };
    const int x0 = std::max(160, bar_px + 40);
    colour_bar(x0, "intensity: cell mean (sqrt stretch)", "0", fixed(i_top, 1), false);
    colour_bar(x0 + 320, "elevation, m (black: no data)", fixed(z_lo, 1), fixed(z_hi, 1), true);
    if (picture.cols < fw) {
      cv::Mat padded(picture.rows, fw, CV_8UC3, cv::Scalar(0, 0, 0));
      picture.copyTo(padded(cv::Rect(0, 0, picture.cols, picture.rows)));
      picture = padded;
    }
    cv::vconcat(std::vector<cv::Mat>{picture, footer}, picture);
  }
  if (!cv::imwrite(out, picture)) throw std::runtime_error("cannot write " + out);
  std::cout << "wrote " << out << ": " << picture.cols << " x " << picture.rows << " px at " << fixed(res, 3)
            << " m; intensity 0.." << fixed(i_top, 1) << ", elevation " << fixed(z_lo, 2) << " .. " << fixed(z_hi, 2)
            << " m\n";
  return 0;
}

}  // namespace milepost::map_tool
