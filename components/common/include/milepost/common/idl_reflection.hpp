#pragma once
// Runtime reflection of our own IDL: the text of idl/*.idl (compiled into milepost_msgs) parsed
// into type descriptions, so tools (topic echo, recorder, MCAP schemas) handle every topic type
// with no per-type code and idl/ stays the one source of truth.
//
//   const auto& reg = idl::TypeRegistry::builtin();
//   const idl::Decl& imu = reg.get("milepost::msg::Imu");   // or "milepost/msg/Imu"
//   for (const auto& m : imu.members) ...
//   std::string schema = idl::omgidl_schema("milepost::msg::LidarPose");  // for MCAP
//
// The parser reads the IDL subset fastddsgen and Foxglove both accept: modules, structs, enums,
// typedefs, constants, primitive types, strings, sequences, multi-dimensional arrays, #include of
// another file of the same set. Annotations (@key, @default(...)) are skipped; @value(N) sets an
// enumerator. Unions, struct inheritance, wide strings and `long double` are rejected with
// file:line, because a decoder that guessed their layout would print wrong values silently.
#include <milepost/msg/idl_text.hpp>

#include <cstdint>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace milepost::idl {

// A parse or lookup error; file and line point at the offending IDL text when there is one.
class IdlError : public std::runtime_error {
 public:
  IdlError(std::string file, int line, const std::string& problem);
  const std::string& file() const { return file_; }
  int line() const { return line_; }  // 1-based; 0 when not about a line (lookups)

 private:
  std::string file_;
  int line_;
};

// Wire-level primitive types. The IDL spellings map onto these (`unsigned long` -> UInt32,
// `uint8` and `octet` are distinct only in how they print).
enum class Primitive : uint8_t {
  Bool,
  Octet,
  Char,
  Int8,
  UInt8,
  Int16,
  UInt16,
  Int32,
  UInt32,
  Int64,
  UInt64,
  Float32,
  Float64,
  String,
};

// Bytes on the wire (and CDR alignment); 0 for String, which is length-prefixed.
size_t primitive_size(Primitive p);
// The IDL spelling used when writing schemas ("unsigned long", "octet", "string").
const char* primitive_idl_name(Primitive p);

struct Decl;

// An array dimension or a sequence/string bound. `constant` is kept so a schema can say
// `sequence<float, POINT_CLOUD_MAX_POINTS>` again instead of a bare number.
struct Extent {
  uint64_t value = 0;                // 0 = unbounded (sequence and string bounds only)
  const Decl* constant = nullptr;    // set when written as the name of a constant
};

// A type as written in a member, typedef or constant.
struct TypeSpec {
  enum class Kind : uint8_t { Primitive, Sequence, Array, Named };
  Kind kind = Kind::Primitive;
  Primitive primitive = Primitive::Bool;    // Primitive
  Extent bound;                             // Sequence, and Primitive::String
  std::vector<Extent> dims;                 // Array, outermost first: m[3][4] -> {3, 4}
  std::shared_ptr<const TypeSpec> element;  // Sequence, Array
  const Decl* decl = nullptr;               // Named: a struct, enum or typedef
};

// Follows typedefs until the type is a primitive, sequence, array, struct or enum.
const TypeSpec& resolve(const TypeSpec& type);

struct Member {
  std::string name;
  TypeSpec type;
  int line = 0;
};

struct Enumerator {
  std::string name;
  uint32_t value = 0;
};

using ConstValue = std::variant<int64_t, uint64_t, double, bool, std::string>;

// A named declaration. One struct for all four kinds keeps lookups and dependency walks uniform.
struct Decl {
  enum class Kind : uint8_t { Struct, Enum, Typedef, Const };
  Kind kind = Kind::Struct;
  std::string name;       // "Imu"
  std::string scope;      // "milepost::msg" (empty at global scope)
  std::string qualified;  // "milepost::msg::Imu"
  std::string file;       // "Sensors.idl"
  int line = 0;
  std::vector<Member> members;          // Struct, in wire order
  std::vector<Enumerator> enumerators;  // Enum
  TypeSpec type;                        // Typedef: the aliased type; Const: the constant's type
  ConstValue value;                     // Const

  const Member* member(std::string_view member_name) const;
  const Enumerator* enumerator(uint32_t v) const;
};

// Every declaration of a set of IDL files, addressable by fully qualified name. Decl pointers
// stay valid for the registry's lifetime (moves included); decoded values point into it.
class TypeRegistry {
 public:
  TypeRegistry() = default;
  // Parses every file; `#include "X.idl"` resolves to the file of that path in `files` (or,
  // failing that, of that file name), and each file is read once however many include it. An
  // include is read at global scope, where IDL files put them.
  explicit TypeRegistry(const std::vector<msg::IdlFile>& files);
  TypeRegistry(TypeRegistry&&) = default;
  TypeRegistry& operator=(TypeRegistry&&) = default;
  TypeRegistry(const TypeRegistry&) = delete;
  TypeRegistry& operator=(const TypeRegistry&) = delete;

  // One self-contained IDL text, e.g. the `omgidl` schema of an MCAP channel.
  static TypeRegistry from_text(const std::string& file_name, const std::string& text);

  // The registry of idl/*.idl as compiled into milepost_msgs, parsed on first use.
  static const TypeRegistry& builtin();

  // "milepost::msg::Imu", "::milepost::msg::Imu" or "milepost/msg/Imu"; nullptr if unknown.
  const Decl* find(std::string_view name) const;
  // As find(), but throws IdlError naming the type when it is unknown.
  const Decl& get(std::string_view name) const;
  // A struct by name; throws IdlError when unknown or not a struct.
  const Decl& get_struct(std::string_view name) const;

  // Every declaration in parse order (an included file before its includer).
  const std::vector<const Decl*>& decls() const { return order_; }
  std::vector<const Decl*> structs() const;

  // A self-contained IDL text for an MCAP `omgidl` schema record: every declaration `type_name`
  // depends on (structs, enums, typedefs, constants used in bounds), dependencies first, each in
  // its own module wrapping, no #include, no comments.
  std::string omgidl_schema(std::string_view type_name) const;

 private:
  friend class Parser;
  std::vector<std::unique_ptr<Decl>> storage_;
  std::vector<const Decl*> order_;
  std::map<std::string, const Decl*, std::less<>> by_name_;
};

// omgidl_schema() of the builtin registry.
std::string omgidl_schema(const std::string& type_name);

// "milepost/msg/Imu" or "::milepost::msg::Imu" -> "milepost::msg::Imu".
std::string normalize_type_name(std::string_view name);

}  // namespace milepost::idl
