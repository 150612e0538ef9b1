// The IDL reflection's types and the registry; the lexer, parser, constant expressions and
// omgidl schema are in the idl_*.cpp files beside this one.
#include "milepost/common/idl_reflection.hpp"

#include "idl_parser.hpp"

namespace milepost::idl {

IdlError::IdlError(std::string file, int line, const std::string& problem)
    : std::runtime_error(file.empty()   ? "idl: " + problem
                         : line > 0     ? "idl: " + file + ":" + std::to_string(line) + ": " + problem
                                        : "idl: " + file + ": " + problem),
      file_(std::move(file)),
      line_(line) {}

size_t primitive_size(Primitive p) {
  switch (p) {
    case Primitive::Bool:
    case Primitive::Octet:
    case Primitive::Char:
    case Primitive::Int8:
    case Primitive::UInt8: return 1;
    case Primitive::Int16:
    case Primitive::UInt16: return 2;
    case Primitive::Int32:
    case Primitive::UInt32:
    case Primitive::Float32: return 4;
    case Primitive::Int64:
    case Primitive::UInt64:
    case Primitive::Float64: return 8;
    case Primitive::String: return 0;
  }
  return 0;
}

const char* primitive_idl_name(Primitive p) {
  switch (p) {
    case Primitive::Bool: return "boolean";
    case Primitive::Octet: return "octet";
    case Primitive::Char: return "char";
    case Primitive::Int8: return "int8";
    case Primitive::UInt8: return "uint8";
    case Primitive::Int16: return "short";
    case Primitive::UInt16: return "unsigned short";
    case Primitive::Int32: return "long";
    case Primitive::UInt32: return "unsigned long";
    case Primitive::Int64: return "long long";
    case Primitive::UInt64: return "unsigned long long";
    case Primitive::Float32: return "float";
    case Primitive::Float64: return "double";
    case Primitive::String: return "string";
  }
  return "?";
}

const TypeSpec& resolve(const TypeSpec& type) {
  const TypeSpec* t = &type;
  // A typedef chain is finite: a typedef can only name declarations that precede it.
  while (t->kind == TypeSpec::Kind::Named && t->decl->kind == Decl::Kind::Typedef) t = &t->decl->type;
  return *t;
}

const Member* Decl::member(std::string_view member_name) const {
  for (const auto& m : members)
    if (m.name == member_name) return &m;
  return nullptr;
}

const Enumerator* Decl::enumerator(uint32_t v) const {
  for (const auto& e : enumerators)
    if (e.value == v) return &e;
  return nullptr;
}

std::string normalize_type_name(std::string_view name) {
  std::string out;
  out.reserve(name.size() + 8);
  for (char c : name) {
    if (c == '/')
      out += "::";
    else
      out += c;
  }
  if (out.rfind("::", 0) == 0) out.erase(0, 2);
  return out;
}

// ---------------------------------------------------------------------------------------------
// Registry

TypeRegistry::TypeRegistry(const std::vector<msg::IdlFile>& files) {
  Parser p(*this, files);
  p.parse_all();
}

TypeRegistry TypeRegistry::from_text(const std::string& file_name, const std::string& text) {
  return TypeRegistry(std::vector<msg::IdlFile>{{file_name, text}});
}

const TypeRegistry& TypeRegistry::builtin() {
  static const TypeRegistry registry(msg::idl_files());
  return registry;
}

const Decl* TypeRegistry::find(std::string_view name) const {
  auto it = by_name_.find(normalize_type_name(name));
  return it == by_name_.end() ? nullptr : it->second;
}

const Decl& TypeRegistry::get(std::string_view name) const {
  if (const Decl* d = find(name)) return *d;
  throw IdlError("", 0, "unknown type '" + std::string(name) + "'");
}

const Decl& TypeRegistry::get_struct(std::string_view name) const {
  const Decl& d = get(name);
  if (d.kind != Decl::Kind::Struct) throw IdlError(d.file, d.line, "'" + d.qualified + "' is not a struct");
  return d;
}

std::vector<const Decl*> TypeRegistry::structs() const {
  std::vector<const Decl*> out;
  for (const Decl* d : order_)
    if (d->kind == Decl::Kind::Struct) out.push_back(d);
  return out;
}

}  // namespace milepost::idl
