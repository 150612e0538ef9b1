// LZF decompression, as PCL writes binary_compressed PCD files.
#include <cstring>
#include <stdexcept>
#include <string>

#include "milepost/mapping/point_cloud_file.hpp"

namespace milepost::mapping {

std::vector<uint8_t> lzf_decompress(const uint8_t* data, size_t size, size_t output_size) {
  std::vector<uint8_t> out(output_size);
  size_t ip = 0, op = 0;
  while (ip < size) {
    const unsigned ctrl = data[ip++];
    if (ctrl < 32) {
      const size_t len = ctrl + 1;
      if (ip + len > size) throw std::runtime_error("LZF literal run past the end of the input");
      if (op + len > output_size) throw std::runtime_error("LZF output longer than " + std::to_string(output_size) + " bytes");
      std::memcpy(out.data() + op, data + ip, len);
      ip += len;
      op += len;
    } else {
      size_t len = ctrl >> 5;
      if (len == 7) {
        if (ip >= size) throw std::runtime_error("LZF back reference cut off at the end of the input");
        len += data[ip++];
      }
      len += 2;
      if (ip >= size) throw std::runtime_error("LZF back reference cut off at the end of the input");
      const size_t back = ((ctrl & 0x1fu) << 8) + data[ip++] + 1;
      if (back > op) throw std::runtime_error("LZF back reference before the start of the output");
      if (op + len > output_size) throw std::runtime_error("LZF output longer than " + std::to_string(output_size) + " bytes");
      // Byte by byte: a reference may overlap the bytes it produces (a run).
      for (size_t j = 0; j < len; ++j, ++op) out[op] = out[op - back];
    }
  }
  if (op != output_size) {
    throw std::runtime_error("LZF data decompresses to " + std::to_string(op) + " bytes, expected " +
                             std::to_string(output_size));
  }
  return out;
}

}  // namespace milepost::mapping
