// milepost-map: builds NDT and intensity maps from recorded drives, summarizes and verifies them,
// and draws their layers.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <limits>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "milepost/common/cli.hpp"
#include "milepost/mapping/drive_map.hpp"
#include "milepost/mapping/manifest.hpp"
#include "milepost/mapping/map_builder.hpp"

namespace milepost {
namespace {

namespace fs = std::filesystem;
using namespace mapping;

constexpr const char* kProgram = "milepost-map";
constexpr const char* kSummary =
    "Build, summarize, verify and draw NDT and intensity maps.\n"
    "\n"
    "commands:\n"
    "  build   build a map from recorded drives (MCAP with /ground_truth/pose and /sensors/lidar/points)\n"
    "  info    summarize a map directory; --verify checks every tile\n"
    "  render  draw the intensity and elevation layers of a map as a PNG\n"
    "\n"
    "Run 'milepost-map COMMAND --help' for the options of a command.";

std::string fixed(double value, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, value);
  return buf;
}

std::string megabytes(uint64_t bytes) { return fixed(static_cast<double>(bytes) / 1e6, 3) + " MB"; }

// Bytes of the manifest and of every tile it lists.
uint64_t bytes_on_disk(const std::string& dir, const MapManifest& manifest) {
  uint64_t total = 0;
  std::error_code ec;
  const auto manifest_size = fs::file_size(fs::path(dir) / kManifestFileName, ec);
  if (!ec) total += manifest_size;
  for (const auto& t : manifest.tiles) {
    const auto size = fs::file_size(fs::path(dir) / t.file, ec);
    if (!ec) total += size;
  }
  return total;
}

int cmd_build(const std::vector<std::string>& argv) {
  cli::ArgParser args(std::string(kProgram) + " build",
                      "Build a map from recorded drives. Each LiDAR point is placed with the ground-truth pose at "
                      "its own measurement time (deskewed); every drive goes into one map.");
  const DriveMapOptions d;
  args.option("drive", "FILE.mcap", "a recorded drive (repeat for several)", std::nullopt, true)
      .option("out", "DIR", "the map directory to write")
      .option("tile-size", "M", "tile edge, m", "64")
      .option("utm-zone", "Z", "UTM zone of the drives' coordinates, 1..60", "14")
      .option("build-time", "ISO", "build time written to the manifest (ISO-8601)", "unknown")
      .option("max-range", "M", "skip points farther than this from the sensor, m", fixed(d.max_range_m, 1))
      .option("max-height", "M", "skip points higher than this above the truck, m", fixed(d.max_height_m, 1))
      .option("scan-stride", "N", "use every N-th scan", std::to_string(d.scan_stride))
      .epilog("example:\n  milepost-map build --drive clips/highway_1/mapping.mcap --out maps/highway_1");
  if (!args.parse(argv)) return 0;
  const std::vector<std::string> drives = args.get_all("drive");
  if (drives.empty()) throw cli::UsageError("--drive: at least one drive is required");
  const std::string out = args.get("out");

  MapBuilderConfig config;
  config.tile_size = args.get_double("tile-size");
  DriveMapOptions options;
  options.max_range_m = args.get_double("max-range");
  options.max_height_m = args.get_double("max-height");
  const long long stride = args.get_int("scan-stride");
  if (stride < 1 || stride > std::numeric_limits<int>::max()) throw cli::UsageError("--scan-stride: must be >= 1");
  options.scan_stride = static_cast<int>(stride);
  const long long zone = args.get_int("utm-zone");
  if (zone < 1 || zone > 60) throw cli::UsageError("--utm-zone: must be 1..60");
  MapBuilder builder = [&] {
    try {
      return MapBuilder(config);
    } catch (const std::invalid_argument& e) {
      throw cli::UsageError(std::string("--tile-size: ") + e.what());
    }
  }();

  ManifestInfo info;
  info.utm_zone = static_cast<int>(zone);
  info.build_time = args.get("build-time");
  for (size_t i = 0; i < drives.size(); ++i) {
    DriveMapStats stats;
    add_drive(builder, drives[i], options, &stats);
    info.source_drives.push_back(fs::path(drives[i]).filename().string());
    std::cout << "drive " << (i + 1) << "/" << drives.size() << " " << drives[i] << ": " << stats.scans
              << " scans, " << stats.poses << " poses, " << stats.points_added << " points added ("
              << stats.points_out_of_range << " beyond range, " << stats.points_too_high << " too high, "
              << stats.points_outside_poses << " outside the poses)" << std::endl;
  }
  const std::vector<Tile> tiles = builder.build();
  if (tiles.empty()) throw std::runtime_error("the drives gave no map content (no voxel or cell has enough points)");
  const MapManifest manifest = write_map(out, tiles, info);
  uint64_t voxels = 0, cells = 0;
  for (const auto& t : manifest.tiles) {
    voxels += t.voxel_count;
    cells += t.cell_count;
  }
  std::cout << "wrote " << out << ": " << manifest.tiles.size() << " tiles, " << voxels << " voxels, " << cells
            << " cells, " << megabytes(bytes_on_disk(out, manifest)) << " on disk" << std::endl;
  return 0;
}

int cmd_info(const std::vector<std::string>& argv) {
  cli::ArgParser args(std::string(kProgram) + " info", "Summarize a map directory.");
  args.positional("DIR", "the map directory (holding map.yaml)")
      .flag("verify", "check every tile against the manifest and its own checksum; exit 1 on any problem");
  if (!args.parse(argv)) return 0;
  const std::string dir = args.positionals()[0];
  const bool verify = args.has("verify");
  if (verify) {
    // A manifest that does not parse is a verification problem, not a crash of the summary.
    std::error_code ec;
    if (!fs::exists(fs::path(dir) / kManifestFileName, ec)) {
      std::cout << "problem: " << (fs::path(dir) / kManifestFileName).string() << ": no such file\n";
      return 1;
    }
  }
  MapManifest m;
  try {
    m = read_manifest(dir);
  } catch (const std::exception& e) {
    if (!verify) throw;
    std::cout << "problem: " << e.what() << "\n";
    return 1;
  }
  uint64_t voxels = 0, cells = 0;
  int32_t xmin = std::numeric_limits<int32_t>::max(), ymin = xmin;
  int32_t xmax = std::numeric_limits<int32_t>::min(), ymax = xmax;
  for (const auto& t : m.tiles) {
    voxels += t.voxel_count;
    cells += t.cell_count;
    xmin = std::min(xmin, t.index.x);
    xmax = std::max(xmax, t.index.x);
    ymin = std::min(ymin, t.index.y);
    ymax = std::max(ymax, t.index.y);
  }
  std::cout << "map:            " << dir << "\n"
            << "format:         " << m.format_version << "\n"
            << "utm zone:       " << m.info.utm_zone << (m.info.hemisphere == Hemisphere::North ? "N" : "S") << "\n"
            << "build time:     " << m.info.build_time << "\n"
            << "source drives:  ";
  for (size_t i = 0; i < m.info.source_drives.size(); ++i) std::cout << (i ? ", " : "") << m.info.source_drives[i];
  std::cout << "\n"
            << "tile size:      " << fixed(m.tile_size, 3) << " m\n"
            << "ndt voxel:      " << fixed(m.ndt_voxel_size, 3) << " m\n"
            << "intensity cell: " << fixed(m.intensity_cell_size, 3) << " m\n"
            << "tiles:          " << m.tiles.size() << "\n"
            << "voxels:         " << voxels << "\n"
            << "cells:          " << cells << "\n"
            << "on disk:        " << megabytes(bytes_on_disk(dir, m)) << "\n";
  if (!m.tiles.empty()) {
    std::cout << "extent (UTM):   E " << fixed(xmin * m.tile_size, 1) << " .. " << fixed((xmax + 1) * m.tile_size, 1)
              << ", N " << fixed(ymin * m.tile_size, 1) << " .. " << fixed((ymax + 1) * m.tile_size, 1) << "\n";
  }
  if (!verify) return 0;
  const std::vector<std::string> problems = verify_map(dir);
  for (const auto& p : problems) std::cout << "problem: " << p << "\n";
  if (!problems.empty()) {
    std::cout << "verify: " << problems.size() << " problem(s)\n";
    return 1;
  }
  std::cout << "verify: all " << m.tiles.size() << " tiles sound\n";
  return 0;
}

// Pixels [c0, c1) x [r0, r1) covered by a square of the world, clipped to the picture; the picture's
// row 0 is its north edge.
struct PixelBox {
  int c0, c1, r0, r1;
};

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
  auto percentile = [](std::vector<double> v, double q) {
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
  if (!cv::imwrite(out, picture)) throw std::runtime_error("cannot write " + out);
  std::cout << "wrote " << out << ": " << picture.cols << " x " << picture.rows << " px at " << fixed(res, 3)
            << " m; intensity 0.." << fixed(i_top, 1) << ", elevation " << fixed(z_lo, 2) << " .. " << fixed(z_hi, 2)
            << " m\n";
  return 0;
}

}  // namespace
}  // namespace milepost

int main(int argc, char** argv) {
  using namespace milepost;
  return cli::run_main(kProgram, [&]() -> int {
    if (argc < 2) throw cli::UsageError("missing COMMAND (build, info, render)");
    const std::string cmd = argv[1];
    if (cmd == "--help" || cmd == "-h" || cmd == "help") {
      std::cout << "usage: " << kProgram << " COMMAND [options]\n\n" << kSummary << "\n";
      return 0;
    }
    const std::vector<std::string> args(argv + 2, argv + argc);
    if (cmd == "build") return cmd_build(args);
    if (cmd == "info") return cmd_info(args);
    if (cmd == "render") return cmd_render(args);
    throw cli::UsageError("unknown command '" + cmd + "' (build, info, render)");
  });
}
