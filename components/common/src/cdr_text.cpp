// A decoded value as text: YAML as `ros2 topic echo` prints it, and JSON.
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>

#include "milepost/common/cdr_value.hpp"
#include "milepost/common/text.hpp"

namespace milepost::cdr {

using idl::Primitive;

namespace {


// Shortest digits that read back to the same value (float32 as float), laid out as Python's
// repr() does, which is what `ros2 topic echo` shows: fixed notation for exponents -4..15 with at
// least one decimal ("1.0", "0.0001"), scientific otherwise ("1e-05", "1.5e+16").
std::string float_text(double v, bool as_float) {
  char buf[64];
  auto r = as_float ? std::to_chars(buf, buf + sizeof buf, static_cast<float>(v), std::chars_format::scientific)
                    : std::to_chars(buf, buf + sizeof buf, v, std::chars_format::scientific);
  std::string sci(buf, r.ptr);  // "-1.2345e+03"
  size_t e = sci.find('e');
  int exp = std::atoi(sci.c_str() + e + 1);
  if (exp < -4 || exp >= 16) return sci;
  bool negative = sci[0] == '-';
  std::string digits;
  for (size_t i = negative ? 1 : 0; i < e; ++i)
    if (sci[i] != '.') digits += sci[i];
  std::string out = negative ? "-" : "";
  if (exp < 0) {
    out += "0." + std::string(static_cast<size_t>(-exp - 1), '0') + digits;
  } else {
    size_t int_len = static_cast<size_t>(exp) + 1;
    if (digits.size() <= int_len) {
      out += digits + std::string(int_len - digits.size(), '0') + ".0";
    } else {
      out += digits.substr(0, int_len) + "." + digits.substr(int_len);
    }
  }
  return out;
}

// Length of the valid UTF-8 sequence starting at s[i], or 0.
void hex_escape(std::string& out, const char* prefix, unsigned value, int digits) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "%s%0*x", prefix, digits, value);
  out += buf;
}

bool looks_special_in_yaml(std::string_view s) {
  static const char* words[] = {"true", "false", "yes", "no", "on", "off", "null", "y", "n", "~"};
  std::string lower;
  for (char c : s) lower += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  for (const char* w : words)
    if (lower == w) return true;
  char c = s[0];
  if (std::isdigit(static_cast<unsigned char>(c)) || c == '+' || c == '-' || c == '.') return true;
  if (std::string_view("?:,[]{}#&*!|>'\"%@`=<").find(c) != std::string_view::npos) return true;
  if (s.find(": ") != std::string_view::npos || s.find(" #") != std::string_view::npos) return true;
  return s.back() == ' ' || s.back() == ':' || s.front() == ' ';
}

std::string yaml_string(std::string_view s) {
  bool printable = true;
  for (size_t i = 0; i < s.size() && printable;) {
    size_t n = text::utf8_length(s, i);
    unsigned char c = static_cast<unsigned char>(s[i]);
    printable = n > 0 && !(n == 1 && (c < 0x20 || c == 0x7f));
    i += n ? n : 1;
  }
  if (!printable) {
    std::string out = "\"";
    for (size_t i = 0; i < s.size();) {
      size_t n = text::utf8_length(s, i);
      unsigned char c = static_cast<unsigned char>(s[i]);
      if (n > 1) {
        out.append(s.substr(i, n));
        i += n;
        continue;
      }
      ++i;
      if (c == '"' || c == '\\') {
        out += '\\';
        out += static_cast<char>(c);
      } else if (c == '\n') {
        out += "\\n";
      } else if (c == '\t') {
        out += "\\t";
      } else if (c < 0x20 || c >= 0x7f) {
        hex_escape(out, "\\x", c, 2);
      } else {
        out += static_cast<char>(c);
      }
    }
    return out + "\"";
  }
  if (!s.empty() && !looks_special_in_yaml(s)) return std::string(s);
  std::string out = "'";
  for (char c : s) {
    if (c == '\'') out += '\'';
    out += c;
  }
  return out + "'";
}

std::string scalar_text(const Scalar& s, Primitive p, bool json) {
  if (auto b = std::get_if<bool>(&s)) return *b ? "true" : "false";
  if (auto i = std::get_if<int64_t>(&s)) return std::to_string(*i);
  if (auto u = std::get_if<uint64_t>(&s)) return std::to_string(*u);
  if (auto str = std::get_if<std::string>(&s)) return json ? text::json_string(*str) : yaml_string(*str);
  double d = std::get<double>(s);
  if (std::isnan(d)) return json ? "null" : ".nan";
  if (std::isinf(d)) return json ? "null" : (d > 0 ? ".inf" : "-.inf");
  // JSON keeps a float32 as its exact double value, lossless for a reader of any precision.
  return float_text(d, p == Primitive::Float32 && !json);
}

// The enumerator's name, or its number when it has none.
std::string enum_text(const Value& v, bool json) {
  const std::string_view label = v.enum_label();
  return json && !label.empty() ? text::json_string(label) : v.as_string();
}

// Text of a value that fits on its key's line, or "" when it needs a block of its own.
std::string inline_text(const Value& v) {
  switch (v.kind) {
    case Value::Kind::Scalar: return scalar_text(v.scalar, v.primitive, false);
    case Value::Kind::Enum: return enum_text(v, false);
    case Value::Kind::Struct: return v.items.empty() ? "{}" : "";
    case Value::Kind::List: return v.size() == 0 ? "[]" : "";
  }
  return "";
}

class YamlWriter {
 public:
  YamlWriter(std::string& out, const PrintOptions& o) : out_(out), o_(o) {}

  // The fields of a struct at column `ind`; the first one's indentation is already written when
  // it follows a list dash.
  void fields(const Value& v, size_t ind, bool first_inline) {
    for (size_t i = 0; i < v.items.size(); ++i) {
      if (i > 0 || !first_inline) out_.append(ind, ' ');
      out_ += v.decl->members[i].name;
      out_ += ':';
      const Value& f = v.items[i];
      std::string text = inline_text(f);
      if (!text.empty()) {
        out_ += ' ';
        out_ += text;
        out_ += '\n';
      } else if (f.kind == Value::Kind::Struct) {
        out_ += '\n';
        fields(f, ind + 2, false);
      } else {
        out_ += '\n';
        list(f, ind, false);  // block lists under a key are not indented (PyYAML, ros2 echo)
      }
    }
  }

  void list(const Value& v, size_t ind, bool first_inline) {
    size_t n = v.size();
    size_t shown = o_.max_array == 0 ? n : std::min(n, o_.max_array);
    for (size_t i = 0; i < shown; ++i) {
      if (i > 0 || !first_inline) out_.append(ind, ' ');
      out_ += "- ";
      if (v.typed) {
        item(v.element(i), ind + 2);
      } else {
        item(v.items[i], ind + 2);
      }
    }
    if (shown < n) {
      if (shown > 0 || !first_inline) out_.append(ind, ' ');
      out_ += "- ... (" + std::to_string(n - shown) + " more)\n";
    }
  }

  void item(const Value& v, size_t ind) {
    std::string text = inline_text(v);
    if (!text.empty()) {
      out_ += text;
      out_ += '\n';
    } else if (v.kind == Value::Kind::Struct) {
      fields(v, ind, true);
    } else {
      list(v, ind, true);
    }
  }

 private:
  std::string& out_;
  const PrintOptions& o_;
};

void write_json(std::string& out, const Value& v) {
  switch (v.kind) {
    case Value::Kind::Scalar: out += scalar_text(v.scalar, v.primitive, true); return;
    case Value::Kind::Enum: out += enum_text(v, true); return;
    case Value::Kind::Struct:
      out += '{';
      for (size_t i = 0; i < v.items.size(); ++i) {
        if (i) out += ',';
        out += text::json_string(v.decl->members[i].name);
        out += ':';
        write_json(out, v.items[i]);
      }
      out += '}';
      return;
    case Value::Kind::List: {
      out += '[';
      size_t n = v.size();
      for (size_t i = 0; i < n; ++i) {
        if (i) out += ',';
        if (v.typed)
          out += scalar_text(v.element(i).scalar, v.primitive, true);
        else
          write_json(out, v.items[i]);
      }
      out += ']';
      return;
    }
  }
}

}  // namespace

std::string to_yaml(const Value& v, const PrintOptions& options) {
  std::string out;
  YamlWriter w(out, options);
  std::string text = inline_text(v);
  if (!text.empty())
    out = text + "\n";
  else if (v.kind == Value::Kind::Struct)
    w.fields(v, 0, false);
  else
    w.list(v, 0, false);
  return out;
}

std::string to_json(const Value& v) {
  std::string out;
  write_json(out, v);
  return out;
}

}  // namespace milepost::cdr
