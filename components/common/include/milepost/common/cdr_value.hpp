#pragma once
// A dynamic decoder of plain CDR (XCDR1, what Fast DDS 2.9 writes by default) for any type of the
// IDL registry, so `milepost-topic echo`, the recorder and the replayer read every topic from its
// bytes alone (a RawSample) with no generated code.
//
//   const auto& reg = idl::TypeRegistry::builtin();
//   cdr::Value v = cdr::decode(reg.get_struct("milepost::msg::Imu"), sample.data);
//   double ax = v.at("linear_acceleration.x").as_double();
//   std::cout << cdr::to_yaml(v);   // like `ros2 topic echo`
//
// Layout rules (OMG XTypes 1.3, section 7.4.1 "XCDR version 1"): the payload starts with a 4-byte
// encapsulation header (00 01 = little endian, 00 00 = big endian, then 2 option bytes); every
// primitive is aligned to its size (8-byte types to 8) counted from the first byte after the
// header; string = uint32 length including the NUL, then the bytes; sequence = uint32 count, then
// the elements; array = the elements only; enum = uint32; boolean and octet = 1 byte.
//
// Untrusted input: every read is bounds-checked, and a count is checked against the bytes left
// before anything is allocated, so a truncated or corrupt sample throws CdrError (with the offset
// and the field) and never crashes or allocates gigabytes.
#include <milepost/common/idl_reflection.hpp>

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace milepost::cdr {

class CdrError : public std::runtime_error {
 public:
  CdrError(size_t offset, std::string path, const std::string& problem);
  // Byte offset in the payload (the encapsulation header included), where decoding stopped.
  size_t offset() const { return offset_; }
  // The field being decoded, e.g. "pose.covariance[3]"; empty at the top level.
  const std::string& path() const { return path_; }

 private:
  size_t offset_;
  std::string path_;
};

// A primitive value. Signed integers are int64_t, unsigned (and octet) uint64_t, floats double,
// char a one-character string; Value::primitive keeps the wire type for printing.
using Scalar = std::variant<bool, int64_t, uint64_t, double, std::string>;

// A sequence or array of one primitive type kept as one contiguous typed vector: a 300k-point
// PointCloud field is one allocation and one memcpy instead of 300k Values, and a consumer gets
// its std::vector<float> directly. Bool, octet and uint8 use uint8_t; char and int8 int8_t.
using PrimitiveBuffer =
    std::variant<std::vector<uint8_t>, std::vector<int8_t>, std::vector<int16_t>, std::vector<uint16_t>,
                 std::vector<int32_t>, std::vector<uint32_t>, std::vector<int64_t>, std::vector<uint64_t>,
                 std::vector<float>, std::vector<double>>;

// A decoded sample as a generic tree. Struct and enum values point at their idl::Decl (field
// names, labels), so the registry must outlive them (the builtin one always does).
struct Value {
  enum class Kind : uint8_t { Scalar, Enum, Struct, List };
  Kind kind = Kind::Scalar;
  idl::Primitive primitive = idl::Primitive::Bool;  // Scalar; List with `typed`: the element type
  Scalar scalar;                                    // Scalar; Enum: the numeric value (uint64_t)
  const idl::Decl* decl = nullptr;                  // Struct, Enum
  std::vector<Value> items;  // Struct: the fields in declaration order; List: the elements
  bool typed = false;        // List: the elements are in `buffer`, not in `items`
  PrimitiveBuffer buffer;

  // List length (typed or not), or the number of struct fields.
  size_t size() const;
  // A struct field by name; throws std::out_of_range naming the field.
  const Value& field(std::string_view name) const;
  // The value at a path such as "header.stamp.sec", "covariance[35]" or "counters[1].key".
  // Returned by copy because an element of a typed list has no Value of its own.
  Value at(std::string_view path) const;
  // Element i of a list as a Value (a Scalar for typed lists).
  Value element(size_t i) const;

  // Scalar (or Enum) conversions; throw std::invalid_argument when the value is not a number.
  double as_double() const;
  int64_t as_int() const;
  uint64_t as_uint() const;
  bool as_bool() const;
  // A string or char scalar, or an enum's label.
  std::string as_string() const;
  // The enumerator name, or "" for a value the enum does not list.
  std::string_view enum_label() const;

  // The typed buffer of a primitive list, e.g. v.field("x").vector<float>(); throws
  // std::bad_variant_access for another element type, std::invalid_argument if not typed.
  template <typename T>
  const std::vector<T>& vector() const {
    if (kind != Kind::List || !typed) throw std::invalid_argument("cdr::Value: not a primitive list");
    return std::get<std::vector<T>>(buffer);
  }
};

// Decodes one serialized sample of struct `type`: the payload as Fast DDS hands it over,
// encapsulation header included. Trailing bytes after the last field (alignment padding) are
// ignored. Parameter-list and XCDR2 encapsulations are refused with a CdrError.
Value decode(const idl::Decl& type, const uint8_t* data, size_t size);
inline Value decode(const idl::Decl& type, const std::vector<uint8_t>& payload) {
  return decode(type, payload.data(), payload.size());
}
// By name, from the builtin registry ("milepost::msg::Imu" or "milepost/msg/Imu").
Value decode(std::string_view type_name, const uint8_t* data, size_t size);

struct PrintOptions {
  // Lists longer than this show their first max_array elements and "... (N more)"; 0 = all
  // (`--full`). Long point clouds would otherwise flood the terminal.
  size_t max_array = 16;
};

// YAML in the layout of `ros2 topic echo`: nested indentation, enums by label, block lists.
// Floats print as the shortest text that reads back to the same float or double.
std::string to_yaml(const Value& v, const PrintOptions& options = {});

// One-line JSON, every list in full, numbers at full precision (shortest round-trip text,
// integers exact); enums as their label; NaN and infinities as null, which JSON cannot express.
std::string to_json(const Value& v);

}  // namespace milepost::cdr
