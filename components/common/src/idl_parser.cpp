#include "idl_parser.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace milepost::idl {

void Parser::parse_all() {
  for (const auto& f : files_) parse_file(f, "", 0);
}

std::string Parser::base_name(const std::string& path) {
  size_t p = path.find_last_of("/\\");
  return p == std::string::npos ? path : path.substr(p + 1);
}

bool Parser::ends_with_path(const std::string& path, const std::string& tail) {
  return path.size() > tail.size() && path.compare(path.size() - tail.size(), tail.size(), tail) == 0 &&
         (path[path.size() - tail.size() - 1] == '/' || path[path.size() - tail.size() - 1] == '\\');
}

const msg::IdlFile* Parser::include_target(const std::string& target) const {
  for (const auto& f : files_)
    if (f.name == target) return &f;
  for (const auto& f : files_)
    if (ends_with_path(f.name, target) || ends_with_path(target, f.name)) return &f;
  for (const auto& f : files_)
    if (base_name(f.name) == base_name(target)) return &f;
  return nullptr;
}

void Parser::parse_file(const msg::IdlFile& f, const std::string& from, int from_line) {
  const std::string& name = f.name;
  auto st = state_.find(name);
  if (st != state_.end()) {
    if (st->second == 1 && !from.empty())
      throw IdlError(from, from_line, "#include cycle through '" + name + "'");
    return;
  }
  state_[name] = 1;
  Cursor c;
  c.file = name;
  c.toks = Lexer(c.file, f.text).run();
  Cursor* saved = c_;
  c_ = &c;
  while (cur().kind != Token::Kind::End) definition();
  c_ = saved;
  state_[name] = 2;
}

const Token& Parser::ahead(size_t k) const {
  size_t j = std::min(c_->i + k, c_->toks.size() - 1);
  return c_->toks[j];
}

void Parser::next() {
  if (c_->i + 1 < c_->toks.size()) ++c_->i;
}

void Parser::fail(const std::string& problem, int line) const {
  throw IdlError(c_->file, line > 0 ? line : cur().line, problem);
}

std::string Parser::describe(const Token& t) {
  switch (t.kind) {
    case Token::Kind::End: return "end of file";
    case Token::Kind::String: return "string literal";
    case Token::Kind::Include: return "#include";
    default: return "'" + t.text + "'";
  }
}

void Parser::expect(const char* p) {
  if (!is_punct(p)) fail(std::string("expected '") + p + "', found " + describe(cur()));
  next();
}

std::string Parser::identifier(const char* what) {
  if (cur().kind != Token::Kind::Ident) fail(std::string("expected ") + what + ", found " + describe(cur()));
  std::string s = cur().text;
  next();
  return s;
}

std::string Parser::scope_string() const {
  std::string s;
  for (const auto& m : c_->scope) s += (s.empty() ? "" : "::") + m;
  return s;
}

void Parser::definition() {
  if (cur().kind == Token::Kind::Include) {
    const Token t = cur();
    next();
    if (const msg::IdlFile* f = include_target(t.text)) {
      Cursor* saved = c_;
      parse_file(*f, saved->file, t.line);
      c_ = saved;
      return;
    }
    std::string known;
    for (const auto& f : files_) known += (known.empty() ? "" : ", ") + f.name;
    fail("cannot include '" + t.text + "': not among the IDL files (" + known + ")", t.line);
  }
  annotations();
  if (is_punct(";")) {
    next();
    return;
  }
  if (cur().kind != Token::Kind::Ident) fail("expected a definition, found " + describe(cur()));
  const std::string& w = cur().text;
  if (w == "module") {
    next();
    c_->scope.push_back(identifier("a module name"));
    expect("{");
    while (!is_punct("}")) {
      if (cur().kind == Token::Kind::End) fail("missing '}' closing module " + c_->scope.back());
      definition();
    }
    next();
    expect(";");
    c_->scope.pop_back();
  } else if (w == "struct") {
    struct_def();
  } else if (w == "enum") {
    enum_def();
  } else if (w == "typedef") {
    typedef_def();
  } else if (w == "const") {
    const_def();
  } else if (w == "union" || w == "bitmask" || w == "bitset" || w == "interface" || w == "exception" ||
             w == "valuetype" || w == "native") {
    fail("'" + w + "' is not supported (structs, enums, typedefs and constants only)");
  } else {
    fail("expected a definition, found " + describe(cur()));
  }
}

std::optional<Num> Parser::annotations() {
  std::optional<Num> value;
  while (is_punct("@")) {
    int line = cur().line;
    next();
    std::string name = identifier("an annotation name");
    while (is_punct("::")) {
      next();
      name = identifier("an annotation name");
    }
    if (!is_punct("(")) continue;
    if (name == "value") {
      next();
      value = const_expr();
      expect(")");
      continue;
    }
    int depth = 0;
    do {
      if (cur().kind == Token::Kind::End) fail("unterminated annotation @" + name, line);
      if (is_punct("(")) ++depth;
      if (is_punct(")")) --depth;
      next();
    } while (depth > 0);
  }
  return value;
}

std::unique_ptr<Decl> Parser::new_decl(Decl::Kind kind, const std::string& name, int line) {
  auto d = std::make_unique<Decl>();
  d->kind = kind;
  d->name = name;
  d->scope = scope_string();
  d->qualified = d->scope.empty() ? name : d->scope + "::" + name;
  d->file = c_->file;
  d->line = line;
  if (auto it = reg_.by_name_.find(d->qualified); it != reg_.by_name_.end())
    fail("'" + d->qualified + "' is already declared at " + it->second->file + ":" +
             std::to_string(it->second->line),
         line);
  return d;
}

void Parser::commit(std::unique_ptr<Decl> d) {
  reg_.order_.push_back(d.get());
  reg_.by_name_.emplace(d->qualified, d.get());
  reg_.storage_.push_back(std::move(d));
}

void Parser::struct_def() {
  int line = cur().line;
  next();
  std::string name = identifier("a struct name");
  if (is_punct(";")) {  // forward declaration
    next();
    return;
  }
  if (is_punct(":")) fail("struct inheritance is not supported (" + name + ")");
  std::unique_ptr<Decl> d = new_decl(Decl::Kind::Struct, name, line);
  expect("{");
  while (!is_punct("}")) {
    if (cur().kind == Token::Kind::End) fail("missing '}' closing struct " + name, line);
    annotations();
    int mline = cur().line;
    TypeSpec base = type_spec();
    while (true) {
      annotations();
      Member m;
      m.line = mline;
      m.name = identifier("a member name");
      m.type = declarator_type(base);
      if (d->member(m.name)) fail("struct " + name + " has two members named '" + m.name + "'", mline);
      d->members.push_back(std::move(m));
      if (!is_punct(",")) break;
      next();
    }
    expect(";");
  }
  next();
  expect(";");
  commit(std::move(d));
}

void Parser::enum_def() {
  int line = cur().line;
  next();
  std::string name = identifier("an enum name");
  std::unique_ptr<Decl> d = new_decl(Decl::Kind::Enum, name, line);
  expect("{");
  uint32_t next_value = 0;
  while (!is_punct("}")) {
    std::optional<Num> v = annotations();
    Enumerator e;
    e.name = identifier("an enumerator");
    if (v) {
      if (v->kind != Num::Kind::Int || v->big || v->i < 0 || v->i > std::numeric_limits<uint32_t>::max())
        fail("@value of " + e.name + " must be an integer in 0..2^32-1");
      next_value = static_cast<uint32_t>(v->i);
    }
    e.value = next_value++;
    for (const auto& o : d->enumerators)
      if (o.name == e.name) fail("enum " + name + " has two enumerators named '" + e.name + "'");
    d->enumerators.push_back(std::move(e));
    if (is_punct(",")) {
      next();
      continue;
    }
    if (!is_punct("}")) fail("expected ',' or '}' in enum " + name + ", found " + describe(cur()));
  }
  if (d->enumerators.empty()) fail("enum " + name + " has no enumerators", line);
  next();
  expect(";");
  commit(std::move(d));
}

void Parser::typedef_def() {
  int line = cur().line;
  next();
  annotations();
  TypeSpec base = type_spec();
  while (true) {
    std::string name = identifier("a typedef name");
    std::unique_ptr<Decl> d = new_decl(Decl::Kind::Typedef, name, line);
    d->type = declarator_type(base);
    commit(std::move(d));
    if (!is_punct(",")) break;
    next();
  }
  expect(";");
}

void Parser::const_def() {
  int line = cur().line;
  next();
  TypeSpec type = type_spec();
  const TypeSpec& r = resolve(type);
  if (r.kind != TypeSpec::Kind::Primitive) fail("a constant must have a primitive or string type");
  std::string name = identifier("a constant name");
  expect("=");
  Num v = const_expr();
  expect(";");
  std::unique_ptr<Decl> d = new_decl(Decl::Kind::Const, name, line);
  d->type = type;
  d->value = convert(v, r.primitive, name, line);
  commit(std::move(d));
}

ConstValue Parser::convert(const Num& v, Primitive p, const std::string& name, int line) {
  auto bad = [&](const std::string& want) -> ConstValue { fail("constant " + name + " needs " + want, line); };
  switch (p) {
    case Primitive::Bool:
      if (v.kind != Num::Kind::Bool) return bad("TRUE or FALSE");
      return v.b;
    case Primitive::Float32:
    case Primitive::Float64:
      if (v.kind == Num::Kind::Float) return v.f;
      if (v.kind == Num::Kind::Int)
        return v.big ? static_cast<double>(static_cast<uint64_t>(v.i)) : static_cast<double>(v.i);
      return bad("a number");
    case Primitive::String:
      if (v.kind != Num::Kind::String) return bad("a string literal");
      return v.s;
    case Primitive::Char:
      if (v.kind != Num::Kind::Char) return bad("a character literal");
      return v.s;
    default: break;
  }
  if (v.kind != Num::Kind::Int) return bad("an integer");
  size_t bytes = primitive_size(p);
  bool is_signed = p == Primitive::Int8 || p == Primitive::Int16 || p == Primitive::Int32 || p == Primitive::Int64;
  if (is_signed) {
    int64_t lo = bytes == 8 ? std::numeric_limits<int64_t>::min() : -(int64_t{1} << (8 * bytes - 1));
    int64_t hi = bytes == 8 ? std::numeric_limits<int64_t>::max() : (int64_t{1} << (8 * bytes - 1)) - 1;
    if (v.big || v.i < lo || v.i > hi) return bad(std::string("a value that fits ") + primitive_idl_name(p));
    return v.i;
  }
  if (!v.big && v.i < 0) return bad(std::string("a value that fits ") + primitive_idl_name(p));
  uint64_t u = static_cast<uint64_t>(v.i);
  if (bytes < 8 && u >= (uint64_t{1} << (8 * bytes))) return bad(std::string("a value that fits ") + primitive_idl_name(p));
  return u;
}

TypeSpec Parser::primitive(Primitive p) {
  TypeSpec t;
  t.kind = TypeSpec::Kind::Primitive;
  t.primitive = p;
  return t;
}

TypeSpec Parser::type_spec() {
  if (cur().kind != Token::Kind::Ident && !is_punct("::")) fail("expected a type, found " + describe(cur()));
  const std::string w = is_punct("::") ? "::" : cur().text;
  static const std::map<std::string, Primitive> simple = {
      {"boolean", Primitive::Bool},   {"octet", Primitive::Octet},    {"char", Primitive::Char},
      {"float", Primitive::Float32},  {"double", Primitive::Float64}, {"short", Primitive::Int16},
      {"int8", Primitive::Int8},      {"uint8", Primitive::UInt8},    {"int16", Primitive::Int16},
      {"uint16", Primitive::UInt16},  {"int32", Primitive::Int32},    {"uint32", Primitive::UInt32},
      {"int64", Primitive::Int64},    {"uint64", Primitive::UInt64},
  };
  if (auto it = simple.find(w); it != simple.end()) {
    next();
    return primitive(it->second);
  }
  if (w == "long") {
    next();
    if (is_word("long")) {
      next();
      return primitive(Primitive::Int64);
    }
    if (is_word("double")) fail("'long double' is not supported");
    return primitive(Primitive::Int32);
  }
  if (w == "unsigned") {
    next();
    if (is_word("short")) {
      next();
      return primitive(Primitive::UInt16);
    }
    if (is_word("long")) {
      next();
      if (is_word("long")) {
        next();
        return primitive(Primitive::UInt64);
      }
      return primitive(Primitive::UInt32);
    }
    fail("expected 'short' or 'long' after 'unsigned'");
  }
  if (w == "string") {
    next();
    TypeSpec t = primitive(Primitive::String);
    if (is_punct("<")) {
      next();
      t.bound = extent(false);
      expect(">");
    }
    return t;
  }
  if (w == "sequence") {
    next();
    expect("<");
    TypeSpec t;
    t.kind = TypeSpec::Kind::Sequence;
    t.element = std::make_shared<TypeSpec>(type_spec());
    if (is_punct(",")) {
      next();
      t.bound = extent(false);
    }
    expect(">");
    return t;
  }
  if (w == "wstring" || w == "wchar" || w == "fixed" || w == "any" || w == "Object" || w == "map")
    fail("type '" + w + "' is not supported");
  int line = cur().line;
  std::string name = scoped_name();
  const Decl* d = lookup(name);
  if (!d) fail("unknown type '" + name + "'", line);
  if (d->kind == Decl::Kind::Const) fail("'" + name + "' is a constant, not a type", line);
  TypeSpec t;
  t.kind = TypeSpec::Kind::Named;
  t.decl = d;
  return t;
}

TypeSpec Parser::declarator_type(const TypeSpec& base) {
  if (!is_punct("[")) return base;
  TypeSpec t;
  t.kind = TypeSpec::Kind::Array;
  while (is_punct("[")) {
    next();
    t.dims.push_back(extent(true));
    expect("]");
  }
  t.element = std::make_shared<TypeSpec>(base);
  return t;
}

Extent Parser::extent(bool array_dim) {
  int line = cur().line;
  Num v = const_expr();
  if (v.kind != Num::Kind::Int || v.big || v.i < 0 || (array_dim && v.i == 0) ||
      v.i > std::numeric_limits<uint32_t>::max())
    fail(array_dim ? "an array dimension must be an integer in 1..2^32-1"
                   : "a bound must be an integer in 0..2^32-1",
         line);
  Extent e;
  e.value = static_cast<uint64_t>(v.i);
  e.constant = v.single_const;
  return e;
}

std::string Parser::scoped_name() {
  std::string name;
  if (is_punct("::")) {
    name = "::";
    next();
  }
  name += identifier("a name");
  while (is_punct("::")) {
    next();
    name += "::" + identifier("a name");
  }
  return name;
}

const Decl* Parser::lookup(const std::string& name) const {
  auto find = [&](const std::string& q) -> const Decl* {
    auto it = reg_.by_name_.find(q);
    return it == reg_.by_name_.end() ? nullptr : it->second;
  };
  if (name.rfind("::", 0) == 0) return find(name.substr(2));
  std::vector<std::string> scope = c_->scope;
  while (true) {
    std::string prefix;
    for (const auto& m : scope) prefix += m + "::";
    if (const Decl* d = find(prefix + name)) return d;
    if (scope.empty()) return nullptr;
    scope.pop_back();
  }
}

}  // namespace milepost::idl
