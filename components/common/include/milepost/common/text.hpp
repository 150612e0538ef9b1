#pragma once
// Number and string formatting the command-line tools share for their tables and JSON.
#include <cmath>
#include <cstdio>
#include <string>
#include <string_view>

namespace milepost::text {

// A fixed-point number with `digits` decimals.
inline std::string fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

// A JSON number (9 significant digits); null for NaN and infinities, which JSON has no form for.
inline std::string json_number(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

// A JSON string: quotes and backslashes escaped, \n \t \r by name, other control characters as
// \u00XX; valid UTF-8 sequences kept, and a byte that is not UTF-8 becomes the Latin-1 code point
// of the byte (\u00XX), so that the JSON is valid UTF-8 whatever the input.
std::string json_string(std::string_view s);

// The length of the UTF-8 sequence starting at s[i]: 1 to 4, or 0 where none starts there (a
// continuation byte, a truncated or malformed sequence).
size_t utf8_length(std::string_view s, size_t i);

}  // namespace milepost::text
