#pragma once
// A JSON writer with fixed key order: numbers at full precision (the shortest text that reads back
// to the same double), non-finite numbers as null, strings escaped (text::json_string).
#include <charconv>
#include <cmath>
#include <cstdint>
#include <sstream>
#include <string>

#include "milepost/common/text.hpp"

namespace milepost::text {

class JsonWriter {
 public:
  JsonWriter& key(const std::string& k) {
    comma();
    out_ << json_string(k) << ':';
    fresh_ = true;
    return *this;
  }
  JsonWriter& value(double v) {
    comma();
    if (std::isfinite(v)) {
      char buf[40];
      const auto r = std::to_chars(buf, buf + sizeof(buf), v);
      out_ << std::string(buf, r.ptr);
    } else {
      out_ << "null";
    }
    return *this;
  }
  JsonWriter& value(uint64_t v) {
    comma();
    out_ << v;
    return *this;
  }
  JsonWriter& value(bool v) {
    comma();
    out_ << (v ? "true" : "false");
    return *this;
  }
  JsonWriter& value(const std::string& v) {
    comma();
    out_ << json_string(v);
    return *this;
  }
  JsonWriter& value(const char* v) { return value(std::string(v)); }
  JsonWriter& open(char bracket) {
    comma();
    out_ << bracket;
    fresh_ = true;
    return *this;
  }
  JsonWriter& close(char bracket) {
    out_ << bracket;
    fresh_ = false;
    return *this;
  }
  std::string str() const { return out_.str() + "\n"; }

 private:
  void comma() {
    if (!fresh_) out_ << ',';
    fresh_ = false;
  }
  std::ostringstream out_;
  bool fresh_ = true;
};

}  // namespace milepost::text
