#include "milepost/mapping/intensity_cell.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace milepost::mapping {

uint16_t quantize_intensity(double value) {
  const double q = std::round(value * kIntensityQuantizationSteps);
  return static_cast<uint16_t>(std::clamp(q, 0.0, 65535.0));
}

double dequantize_intensity(uint16_t quantized) {
  return static_cast<double>(quantized) / kIntensityQuantizationSteps;
}

CellIndex cell_index_of(double local_x, double local_y, double cell_size) {
  return {static_cast<int32_t>(std::floor(local_x / cell_size)),
          static_cast<int32_t>(std::floor(local_y / cell_size))};
}

void IntensityCellAccumulator::add(double intensity) {
  ++count_;
  const double delta = intensity - mean_;
  mean_ += delta / static_cast<double>(count_);
  m2_ += delta * (intensity - mean_);
}

IntensityCell make_intensity_cell(const CellIndex& index, const IntensityCellAccumulator& acc) {
  IntensityCell cell;
  cell.index = index;
  cell.count = static_cast<uint16_t>(
      std::min<uint64_t>(acc.count(), std::numeric_limits<uint16_t>::max()));
  cell.mean_q = quantize_intensity(acc.mean());
  cell.stddev_q = quantize_intensity(std::sqrt(std::max(acc.variance(), 0.0)));
  return cell;
}

}  // namespace milepost::mapping
