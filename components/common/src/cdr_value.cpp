#include "milepost/common/cdr_value.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <type_traits>

namespace milepost::cdr {

using idl::Decl;
using idl::Primitive;
using idl::TypeSpec;

CdrError::CdrError(size_t offset, std::string path, const std::string& problem)
    : std::runtime_error("cdr: " + problem + " at offset " + std::to_string(offset) +
                         (path.empty() ? std::string() : " (field " + path + ")")),
      offset_(offset),
      path_(std::move(path)) {}

namespace {

constexpr bool kHostLittleEndian = __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__;
constexpr size_t kHeaderSize = 4;

template <typename T>
T byteswap(T v) {
  static_assert(std::is_trivially_copyable_v<T>);
  if constexpr (sizeof(T) == 1) {
    return v;
  } else {
    using U = std::conditional_t<sizeof(T) == 2, uint16_t, std::conditional_t<sizeof(T) == 4, uint32_t, uint64_t>>;
    U u;
    std::memcpy(&u, &v, sizeof u);
    if constexpr (sizeof(T) == 2) u = __builtin_bswap16(u);
    if constexpr (sizeof(T) == 4) u = __builtin_bswap32(u);
    if constexpr (sizeof(T) == 8) u = __builtin_bswap64(u);
    std::memcpy(&v, &u, sizeof u);
    return v;
  }
}

// Calls f(T{}) with the C++ type that holds one element of primitive p in a PrimitiveBuffer.
template <typename F>
decltype(auto) with_cpp_type(Primitive p, F&& f) {
  switch (p) {
    case Primitive::Bool:
    case Primitive::Octet:
    case Primitive::UInt8: return f(uint8_t{});
    case Primitive::Char:
    case Primitive::Int8: return f(int8_t{});
    case Primitive::Int16: return f(int16_t{});
    case Primitive::UInt16: return f(uint16_t{});
    case Primitive::Int32: return f(int32_t{});
    case Primitive::UInt32: return f(uint32_t{});
    case Primitive::Int64: return f(int64_t{});
    case Primitive::UInt64: return f(uint64_t{});
    case Primitive::Float32: return f(float{});
    case Primitive::Float64:
    case Primitive::String: break;  // String never reaches here (not a typed buffer)
  }
  return f(double{});
}

template <typename T>
Scalar to_scalar(Primitive p, T x) {
  if (p == Primitive::Bool) return x != 0;
  if (p == Primitive::Char) return std::string(1, static_cast<char>(x));
  if constexpr (std::is_floating_point_v<T>)
    return static_cast<double>(x);
  else if constexpr (std::is_signed_v<T>)
    return static_cast<int64_t>(x);
  else
    return static_cast<uint64_t>(x);
}

bool is_bulk(const TypeSpec& resolved) {
  return resolved.kind == TypeSpec::Kind::Primitive && resolved.primitive != Primitive::String;
}

// Fewest bytes one value of `t` takes (no padding): the bound for a plausible element count.
uint64_t min_wire_size(const TypeSpec& type) {
  const TypeSpec& t = idl::resolve(type);
  switch (t.kind) {
    case TypeSpec::Kind::Primitive: return t.primitive == Primitive::String ? 4 : idl::primitive_size(t.primitive);
    case TypeSpec::Kind::Sequence: return 4;
    case TypeSpec::Kind::Array: {
      uint64_t n = min_wire_size(*t.element);
      for (const auto& d : t.dims) n = std::min<uint64_t>(n * d.value, uint64_t{1} << 40);
      return n;
    }
    case TypeSpec::Kind::Named: {
      if (t.decl->kind == Decl::Kind::Enum) return 4;
      uint64_t n = 0;
      for (const auto& m : t.decl->members) n = std::min<uint64_t>(n + min_wire_size(m.type), uint64_t{1} << 40);
      return n;
    }
  }
  return 0;
}

class Decoder {
 public:
  Decoder(const uint8_t* body, size_t size, bool swap) : p_(body), n_(size), swap_(swap) {}

  Value read_struct(const Decl& d) {
    Value v;
    v.kind = Value::Kind::Struct;
    v.decl = &d;
    v.items.reserve(d.members.size());
    for (const auto& m : d.members) {
      path_.push_back({&m.name, 0});
      v.items.push_back(read(m.type));
      path_.pop_back();
    }
    return v;
  }

 private:
  struct Segment {
    const std::string* name;  // nullptr: an index
    size_t index;
  };

  [[noreturn]] void fail(const std::string& problem) const {
    std::string path;
    for (const auto& s : path_) {
      if (s.name)
        path += (path.empty() ? "" : ".") + *s.name;
      else
        path += "[" + std::to_string(s.index) + "]";
    }
    throw CdrError(pos_ + kHeaderSize, path, problem);
  }

  size_t left() const { return n_ - pos_; }

  void need(size_t bytes, const char* what) {
    if (bytes > left())
      fail(std::string("truncated: ") + what + " needs " + std::to_string(bytes) + " bytes, " +
           std::to_string(left()) + " left");
  }

  void align(size_t a) {
    size_t pad = (a - pos_ % a) % a;
    need(pad, "alignment padding");
    pos_ += pad;
  }

  template <typename T>
  T raw(const char* what) {
    align(sizeof(T));
    need(sizeof(T), what);
    T v;
    std::memcpy(&v, p_ + pos_, sizeof(T));
    pos_ += sizeof(T);
    return swap_ ? byteswap(v) : v;
  }

  uint32_t count(const char* what) { return raw<uint32_t>(what); }

  Value read(const TypeSpec& type) {
    const TypeSpec& t = idl::resolve(type);
    switch (t.kind) {
      case TypeSpec::Kind::Primitive: return read_scalar(t.primitive);
      case TypeSpec::Kind::Named: {
        if (t.decl->kind == Decl::Kind::Struct) return read_struct(*t.decl);
        Value v;
        v.kind = Value::Kind::Enum;
        v.decl = t.decl;
        v.scalar = static_cast<uint64_t>(raw<uint32_t>("an enum"));
        return v;
      }
      case TypeSpec::Kind::Sequence: {
        uint32_t n = count("a sequence length");
        return read_list(*t.element, n);
      }
      case TypeSpec::Kind::Array: return read_array(*t.element, t.dims, 0);
    }
    fail("unsupported type");
  }

  Value read_scalar(Primitive p) {
    Value v;
    v.kind = Value::Kind::Scalar;
    v.primitive = p;
    if (p == Primitive::String) {
      uint32_t len = count("a string length");
      if (len > left())
        fail("string length " + std::to_string(len) + " exceeds the " + std::to_string(left()) + " bytes left");
      const char* s = reinterpret_cast<const char*>(p_ + pos_);
      pos_ += len;
      // The length counts the terminating NUL; a writer that sends 0 for "" is accepted too.
      v.scalar = std::string(s, len > 0 && s[len - 1] == '\0' ? len - 1 : len);
      return v;
    }
    with_cpp_type(p, [&](auto tag) {
      using T = decltype(tag);
      T x = raw<T>(idl::primitive_idl_name(p));
      if (p == Primitive::Bool && static_cast<uint8_t>(x) > 1)
        fail("invalid boolean byte " + std::to_string(static_cast<unsigned>(x)));
      v.scalar = to_scalar(p, x);
    });
    return v;
  }

  Value read_list(const TypeSpec& element, uint64_t n) {
    Value v;
    v.kind = Value::Kind::List;
    const TypeSpec& e = idl::resolve(element);
    if (is_bulk(e)) {
      v.typed = true;
      v.primitive = e.primitive;
      with_cpp_type(e.primitive, [&](auto tag) { v.buffer = read_bulk<decltype(tag)>(e.primitive, n); });
      return v;
    }
    if (n > left()) {
      uint64_t min = min_wire_size(e);
      if (min > 0 || n > (uint64_t{1} << 20))
        fail(std::to_string(n) + " elements cannot fit in the " + std::to_string(left()) + " bytes left");
    }
    v.items.reserve(n);
    for (uint64_t i = 0; i < n; ++i) {
      path_.push_back({nullptr, i});
      v.items.push_back(read(e));
      path_.pop_back();
    }
    return v;
  }

  Value read_array(const TypeSpec& element, const std::vector<idl::Extent>& dims, size_t level) {
    if (level + 1 == dims.size()) return read_list(element, dims[level].value);
    Value v;
    v.kind = Value::Kind::List;
    uint64_t n = dims[level].value;
    v.items.reserve(std::min<uint64_t>(n, left() + 1));
    for (uint64_t i = 0; i < n; ++i) {
      path_.push_back({nullptr, i});
      v.items.push_back(read_array(element, dims, level + 1));
      path_.pop_back();
    }
    return v;
  }

  template <typename T>
  std::vector<T> read_bulk(Primitive p, uint64_t n) {
    std::vector<T> out;
    if (n == 0) return out;  // Fast CDR does not align an empty sequence's (absent) elements
    align(sizeof(T));
    if (n > left() / sizeof(T))
      fail("truncated: " + std::to_string(n) + " elements of " + idl::primitive_idl_name(p) + " need " +
           std::to_string(n * sizeof(T)) + " bytes, " + std::to_string(left()) + " left");
    out.resize(n);
    std::memcpy(out.data(), p_ + pos_, n * sizeof(T));
    if constexpr (sizeof(T) > 1) {
      if (swap_)
        for (auto& x : out) x = byteswap(x);
    }
    if (p == Primitive::Bool) {
      for (size_t i = 0; i < n; ++i) {
        if (static_cast<uint8_t>(out[i]) > 1) {
          pos_ += i;
          path_.push_back({nullptr, i});
          fail("invalid boolean byte " + std::to_string(static_cast<unsigned>(out[i])));
        }
      }
    }
    pos_ += n * sizeof(T);
    return out;
  }

  const uint8_t* p_;
  size_t n_;
  bool swap_;
  size_t pos_ = 0;
  std::vector<Segment> path_;
};

}  // namespace

// ---------------------------------------------------------------------------------------------

Value decode(const Decl& type, const uint8_t* data, size_t size) {
  if (type.kind != Decl::Kind::Struct)
    throw CdrError(0, "", "'" + type.qualified + "' is not a struct and cannot be a topic type");
  if (size < kHeaderSize)
    throw CdrError(0, "", "payload of " + std::to_string(size) + " bytes has no encapsulation header");
  unsigned kind = (unsigned{data[0]} << 8) | data[1];
  bool little;
  switch (kind) {
    case 0x0000: little = false; break;  // CDR_BE
    case 0x0001: little = true; break;   // CDR_LE
    default: {
      const char* name = kind == 0x0002 || kind == 0x0003   ? "PL_CDR (parameter list)"
                         : kind >= 0x0006 && kind <= 0x0007 ? "XCDR2 plain"
                         : kind >= 0x0008 && kind <= 0x0009 ? "XCDR2 parameter list"
                         : kind >= 0x000a && kind <= 0x000b ? "XCDR2 delimited"
                                                            : "unknown";
      char buf[8];
      std::snprintf(buf, sizeof buf, "%04x", kind);
      throw CdrError(0, "", std::string("encapsulation 0x") + buf + " (" + name + ") is not supported, only XCDR1 CDR_LE/CDR_BE");
    }
  }
  Decoder d(data + kHeaderSize, size - kHeaderSize, little != kHostLittleEndian);
  return d.read_struct(type);
}

Value decode(std::string_view type_name, const uint8_t* data, size_t size) {
  return decode(idl::TypeRegistry::builtin().get_struct(type_name), data, size);
}

size_t Value::size() const {
  if (kind == Kind::List && typed) return std::visit([](const auto& b) { return b.size(); }, buffer);
  return items.size();
}

const Value& Value::field(std::string_view name) const {
  if (kind != Kind::Struct) throw std::out_of_range("cdr::Value: '" + std::string(name) + "' of a non-struct");
  for (size_t i = 0; i < items.size(); ++i)
    if (decl->members[i].name == name) return items[i];
  std::string names;
  for (const auto& m : decl->members) names += (names.empty() ? "" : ", ") + m.name;
  throw std::out_of_range("cdr::Value: " + decl->qualified + " has no field '" + std::string(name) + "' (" + names + ")");
}

Value Value::element(size_t i) const {
  if (kind != Kind::List) throw std::out_of_range("cdr::Value: index into a non-list");
  if (i >= size())
    throw std::out_of_range("cdr::Value: index " + std::to_string(i) + " out of " + std::to_string(size()));
  if (!typed) return items[i];
  Value v;
  v.kind = Kind::Scalar;
  v.primitive = primitive;
  std::visit([&](const auto& b) { v.scalar = to_scalar(primitive, b[i]); }, buffer);
  return v;
}

Value Value::at(std::string_view path) const {
  const Value* cur = this;
  size_t i = 0;
  while (i < path.size()) {
    if (path[i] == '.') ++i;
    if (i < path.size() && path[i] == '[') {
      size_t close = path.find(']', i);
      if (close == std::string_view::npos) throw std::invalid_argument("cdr::Value: bad path '" + std::string(path) + "'");
      size_t index = 0;
      auto r = std::from_chars(path.data() + i + 1, path.data() + close, index);
      if (r.ec != std::errc() || r.ptr != path.data() + close)
        throw std::invalid_argument("cdr::Value: bad index in path '" + std::string(path) + "'");
      i = close + 1;
      if (cur->kind == Kind::List && cur->typed) {
        if (i < path.size()) throw std::out_of_range("cdr::Value: path '" + std::string(path) + "' goes past a primitive");
        return cur->element(index);
      }
      if (cur->kind != Kind::List || index >= cur->items.size())
        throw std::out_of_range("cdr::Value: no element " + std::to_string(index) + " in path '" + std::string(path) + "'");
      cur = &cur->items[index];
      continue;
    }
    size_t end = path.find_first_of(".[", i);
    if (end == std::string_view::npos) end = path.size();
    cur = &cur->field(path.substr(i, end - i));
    i = end;
  }
  return *cur;
}

double Value::as_double() const {
  if (kind == Kind::Enum) return static_cast<double>(std::get<uint64_t>(scalar));
  if (kind == Kind::Scalar) {
    if (auto d = std::get_if<double>(&scalar)) return *d;
    if (auto i = std::get_if<int64_t>(&scalar)) return static_cast<double>(*i);
    if (auto u = std::get_if<uint64_t>(&scalar)) return static_cast<double>(*u);
    if (auto b = std::get_if<bool>(&scalar)) return *b ? 1.0 : 0.0;
  }
  throw std::invalid_argument("cdr::Value: not a number");
}

int64_t Value::as_int() const {
  if (kind == Kind::Scalar || kind == Kind::Enum) {
    if (auto i = std::get_if<int64_t>(&scalar)) return *i;
    if (auto u = std::get_if<uint64_t>(&scalar)) {
      if (*u > static_cast<uint64_t>(std::numeric_limits<int64_t>::max()))
        throw std::out_of_range("cdr::Value: " + std::to_string(*u) + " does not fit int64");
      return static_cast<int64_t>(*u);
    }
  }
  throw std::invalid_argument("cdr::Value: not an integer");
}

uint64_t Value::as_uint() const {
  if (kind == Kind::Scalar || kind == Kind::Enum) {
    if (auto u = std::get_if<uint64_t>(&scalar)) return *u;
    if (auto i = std::get_if<int64_t>(&scalar)) {
      if (*i < 0) throw std::out_of_range("cdr::Value: " + std::to_string(*i) + " is negative");
      return static_cast<uint64_t>(*i);
    }
  }
  throw std::invalid_argument("cdr::Value: not an integer");
}

bool Value::as_bool() const {
  if (kind == Kind::Scalar)
    if (auto b = std::get_if<bool>(&scalar)) return *b;
  throw std::invalid_argument("cdr::Value: not a boolean");
}

std::string Value::as_string() const {
  if (kind == Kind::Enum) {
    const std::string_view label = enum_label();
    return label.empty() ? std::to_string(std::get<uint64_t>(scalar)) : std::string(label);
  }
  if (kind == Kind::Scalar)
    if (auto s = std::get_if<std::string>(&scalar)) return *s;
  throw std::invalid_argument("cdr::Value: not a string");
}

std::string_view Value::enum_label() const {
  if (kind != Kind::Enum) return {};
  const idl::Enumerator* e = decl->enumerator(static_cast<uint32_t>(std::get<uint64_t>(scalar)));
  return e ? std::string_view(e->name) : std::string_view();
}

}  // namespace milepost::cdr
