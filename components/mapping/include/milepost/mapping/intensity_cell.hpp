#pragma once
// Intensity cells (DESIGN.md section 4: 0.125 m 2D cells, mean and variance of the intensity).
// Cells are indexed in the tile's x-y plane relative to its origin.
#include <cstdint>

namespace milepost::mapping {

struct IntensityCellConfig {
  double cell_size = 0.125;  // m, edge of a square cell
  uint32_t min_points = 1;   // a cell with fewer points is not part of the map
};

// Stored intensity quantization: mean and standard deviation as uint16 fixed point with
// kIntensityQuantizationSteps steps per intensity unit, i.e. a resolution of 1/256 and a range of
// [0, 65535 / 256] = [0, 255.996], which covers the 8-bit reflectivity of the sensors we use.
// Values outside the range are clamped to it; the count saturates at 65535.
constexpr double kIntensityQuantizationSteps = 256.0;
uint16_t quantize_intensity(double value);
double dequantize_intensity(uint16_t quantized);

struct CellIndex {
  int32_t x = 0;  // [x, x + 1) * cell_size along the tile's x (east)
  int32_t y = 0;  // likewise along y (north)

  friend bool operator==(const CellIndex& a, const CellIndex& b) { return a.x == b.x && a.y == b.y; }
  friend bool operator!=(const CellIndex& a, const CellIndex& b) { return !(a == b); }
  // Row-major (y, then x): the order cells are stored in a tile.
  friend bool operator<(const CellIndex& a, const CellIndex& b) {
    return a.y != b.y ? a.y < b.y : a.x < b.x;
  }
};

CellIndex cell_index_of(double local_x, double local_y, double cell_size);

// Running count, mean and squared-deviation sum of the intensities of one cell (Welford, double).
class IntensityCellAccumulator {
 public:
  void add(double intensity);

  uint64_t count() const { return count_; }
  double mean() const { return mean_; }
  // Population variance (divided by n): a one-point cell has variance 0, not undefined.
  double variance() const { return count_ > 0 ? m2_ / static_cast<double>(count_) : 0.0; }

 private:
  uint64_t count_ = 0;
  double mean_ = 0.0;
  double m2_ = 0.0;
};

// One cell of a tile's intensity layer, as stored (quantized as stated above).
struct IntensityCell {
  CellIndex index;
  uint16_t count = 0;     // saturating
  uint16_t mean_q = 0;    // mean * 256
  uint16_t stddev_q = 0;  // standard deviation * 256

  double mean() const { return dequantize_intensity(mean_q); }
  double stddev() const { return dequantize_intensity(stddev_q); }
  double variance() const { return stddev() * stddev(); }

  friend bool operator==(const IntensityCell& a, const IntensityCell& b) {
    return a.index == b.index && a.count == b.count && a.mean_q == b.mean_q &&
           a.stddev_q == b.stddev_q;
  }
};

IntensityCell make_intensity_cell(const CellIndex& index, const IntensityCellAccumulator& acc);

}  // namespace milepost::mapping
