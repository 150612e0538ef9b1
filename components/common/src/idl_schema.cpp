// A type as one self-contained omgidl schema (the recorder's MCAP schemas).
#include <set>
#include <sstream>

#include "milepost/common/idl_reflection.hpp"

namespace milepost::idl {

namespace {

// The name of `d` as written inside module `scope`: plain when it lives there, else from the
// root (Foxglove's parser and fastddsgen both resolve `a::b::C` from the enclosing scopes).
std::string name_in(const Decl& d, const std::string& scope) {
  return d.scope == scope ? d.name : d.qualified;
}

std::string extent_text(const Extent& e, const std::string& scope) {
  return e.constant ? name_in(*e.constant, scope) : std::to_string(e.value);
}

std::string type_text(const TypeSpec& t, const std::string& scope) {
  switch (t.kind) {
    case TypeSpec::Kind::Primitive:
      if (t.primitive == Primitive::String && t.bound.value > 0) return "string<" + extent_text(t.bound, scope) + ">";
      return primitive_idl_name(t.primitive);
    case TypeSpec::Kind::Sequence:
      return "sequence<" + type_text(*t.element, scope) +
             (t.bound.value > 0 ? ", " + extent_text(t.bound, scope) : "") + ">";
    case TypeSpec::Kind::Named: return name_in(*t.decl, scope);
    case TypeSpec::Kind::Array: break;  // only reachable through a declarator
  }
  return "?";
}

// "double m[3][4]"
std::string declarator_text(const TypeSpec& t, const std::string& name, const std::string& scope) {
  if (t.kind != TypeSpec::Kind::Array) return type_text(t, scope) + " " + name;
  std::string s = type_text(*t.element, scope) + " " + name;
  for (const auto& d : t.dims) s += "[" + extent_text(d, scope) + "]";
  return s;
}

std::string literal_text(const Decl& c) {
  Primitive p = resolve(c.type).primitive;
  auto quote = [](const std::string& s, char q) {
    std::string out(1, q);
    for (unsigned char ch : s) {
      if (ch == static_cast<unsigned char>(q) || ch == '\\') {
        out += '\\';
        out += static_cast<char>(ch);
      } else if (ch < 0x20 || ch == 0x7f) {
        char buf[8];
        std::snprintf(buf, sizeof buf, "\\x%02x", ch);
        out += buf;
      } else {
        out += static_cast<char>(ch);
      }
    }
    return out + q;
  };
  if (auto v = std::get_if<int64_t>(&c.value)) return std::to_string(*v);
  if (auto v = std::get_if<uint64_t>(&c.value)) return std::to_string(*v);
  if (auto v = std::get_if<bool>(&c.value)) return *v ? "TRUE" : "FALSE";
  if (auto v = std::get_if<std::string>(&c.value)) return quote(*v, p == Primitive::Char ? '\'' : '"');
  double f = std::get<double>(c.value);
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", f);
  std::string s = buf;
  if (s.find_first_of(".en") == std::string::npos) s += ".0";
  return s;
}

void collect(const Decl& d, std::set<const Decl*>& seen, std::vector<const Decl*>& out);

void collect_type(const TypeSpec& t, std::set<const Decl*>& seen, std::vector<const Decl*>& out) {
  if (t.bound.constant) collect(*t.bound.constant, seen, out);
  for (const auto& e : t.dims)
    if (e.constant) collect(*e.constant, seen, out);
  if (t.element) collect_type(*t.element, seen, out);
  if (t.decl) collect(*t.decl, seen, out);
}

void collect(const Decl& d, std::set<const Decl*>& seen, std::vector<const Decl*>& out) {
  if (!seen.insert(&d).second) return;
  collect_type(d.type, seen, out);
  for (const auto& m : d.members) collect_type(m.type, seen, out);
  out.push_back(&d);  // after everything it uses
}

}  // namespace

std::string TypeRegistry::omgidl_schema(std::string_view type_name) const {
  const Decl& root = get(type_name);
  std::set<const Decl*> seen;
  std::vector<const Decl*> order;
  collect(root, seen, order);

  std::ostringstream out;
  for (const Decl* d : order) {
    std::vector<std::string> modules;
    for (size_t b = 0; b < d->scope.size();) {
      size_t e = d->scope.find("::", b);
      modules.push_back(d->scope.substr(b, e == std::string::npos ? std::string::npos : e - b));
      b = e == std::string::npos ? d->scope.size() : e + 2;
    }
    std::string ind;
    for (const auto& m : modules) {
      out << ind << "module " << m << " {\n";
      ind += "  ";
    }
    switch (d->kind) {
      case Decl::Kind::Struct:
        out << ind << "struct " << d->name << " {\n";
        for (const auto& m : d->members) out << ind << "  " << declarator_text(m.type, m.name, d->scope) << ";\n";
        out << ind << "};\n";
        break;
      case Decl::Kind::Enum: {
        // Explicit @value only when the numbering is not the implicit 0, 1, 2, ...
        bool implicit = true;
        for (size_t k = 0; k < d->enumerators.size(); ++k) implicit = implicit && d->enumerators[k].value == k;
        out << ind << "enum " << d->name << " {\n";
        for (size_t k = 0; k < d->enumerators.size(); ++k) {
          out << ind << "  ";
          if (!implicit) out << "@value(" << d->enumerators[k].value << ") ";
          out << d->enumerators[k].name << (k + 1 < d->enumerators.size() ? ",\n" : "\n");
        }
        out << ind << "};\n";
        break;
      }
      case Decl::Kind::Typedef:
        out << ind << "typedef " << declarator_text(d->type, d->name, d->scope) << ";\n";
        break;
      case Decl::Kind::Const:
        out << ind << "const " << type_text(d->type, d->scope) << " " << d->name << " = " << literal_text(*d)
            << ";\n";
        break;
    }
    for (size_t k = modules.size(); k-- > 0;) {
      ind.resize(ind.size() - 2);
      out << ind << "};\n";
    }
  }
  return out.str();
}

std::string omgidl_schema(const std::string& type_name) { return TypeRegistry::builtin().omgidl_schema(type_name); }

}  // namespace milepost::idl
