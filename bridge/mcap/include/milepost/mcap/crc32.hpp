#pragma once
// CRC-32 as zlib computes it (reflected polynomial 0xEDB88320, initial and final XOR 0xFFFFFFFF),
// which MCAP uses for the data section, the summary, chunk records and attachments.
#include <cstddef>
#include <cstdint>

namespace milepost::mcap {

class Crc32 {
 public:
  void update(const void* data, size_t size);
  uint32_t value() const { return ~state_; }
  void reset() { state_ = 0xFFFFFFFFu; }

 private:
  uint32_t state_ = 0xFFFFFFFFu;
};

uint32_t crc32(const void* data, size_t size);

}  // namespace milepost::mcap
