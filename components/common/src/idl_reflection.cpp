#include "milepost/common/idl_reflection.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <functional>
#include <cstdio>
#include <limits>
#include <optional>
#include <set>
#include <sstream>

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
// Lexer

namespace {

struct Token {
  enum class Kind : uint8_t { End, Ident, Int, Float, String, Char, Punct, Include };
  Kind kind = Kind::End;
  std::string text;  // identifier, punctuation, literal content, included file name
  uint64_t int_value = 0;
  double float_value = 0.0;
  int line = 0;
  size_t pos = 0;  // byte offset, to tell `>>` from `> >`
};

class Lexer {
 public:
  Lexer(const std::string& file, const std::string& text) : file_(file), s_(text) {}

  std::vector<Token> run() {
    std::vector<Token> out;
    bool line_start = true;
    while (true) {
      // whitespace and comments
      while (i_ < s_.size()) {
        char c = s_[i_];
        if (c == '\n') {
          ++line_;
          ++i_;
          line_start = true;
        } else if (c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v') {
          ++i_;
        } else if (c == '/' && peek(1) == '/') {
          while (i_ < s_.size() && s_[i_] != '\n') ++i_;
        } else if (c == '/' && peek(1) == '*') {
          int start = line_;
          i_ += 2;
          while (i_ < s_.size() && !(s_[i_] == '*' && peek(1) == '/')) {
            if (s_[i_] == '\n') ++line_;
            ++i_;
          }
          if (i_ >= s_.size()) throw IdlError(file_, start, "unterminated /* comment");
          i_ += 2;
        } else if (c == '#' && line_start) {
          directive(out);
        } else {
          break;
        }
      }
      if (i_ >= s_.size()) break;
      line_start = false;
      Token t;
      t.line = line_;
      t.pos = i_;
      char c = s_[i_];
      if (std::isalpha(static_cast<unsigned char>(c)) || c == '_') {
        size_t b = i_;
        while (i_ < s_.size() && (std::isalnum(static_cast<unsigned char>(s_[i_])) || s_[i_] == '_')) ++i_;
        t.kind = Token::Kind::Ident;
        t.text = s_.substr(b, i_ - b);
      } else if (std::isdigit(static_cast<unsigned char>(c)) ||
                 (c == '.' && std::isdigit(static_cast<unsigned char>(peek(1))))) {
        number(t);
      } else if (c == '"') {
        t.kind = Token::Kind::String;
        t.text = quoted('"');
      } else if (c == '\'') {
        t.kind = Token::Kind::Char;
        t.text = quoted('\'');
        if (t.text.size() != 1) throw IdlError(file_, t.line, "a character literal holds one character");
      } else if (c == ':' && peek(1) == ':') {
        t.kind = Token::Kind::Punct;
        t.text = "::";
        i_ += 2;
      } else if (std::string_view("{}[]()<>;:,=+-*/%&|^~@").find(c) != std::string_view::npos) {
        t.kind = Token::Kind::Punct;
        t.text = std::string(1, c);
        ++i_;
      } else {
        throw IdlError(file_, line_, std::string("unexpected character '") + c + "'");
      }
      out.push_back(std::move(t));
    }
    Token end;
    end.line = line_;
    end.pos = s_.size();
    out.push_back(end);
    return out;
  }

 private:
  char peek(size_t k) const { return i_ + k < s_.size() ? s_[i_ + k] : '\0'; }

  // Preprocessor lines: #include becomes a token; include guards and #pragma are ignored.
  void directive(std::vector<Token>& out) {
    int line = line_;
    std::string text;
    while (i_ < s_.size() && s_[i_] != '\n') {
      if (s_[i_] == '\\' && peek(1) == '\n') {
        i_ += 2;
        ++line_;
        continue;
      }
      text += s_[i_++];
    }
    size_t p = text.find_first_not_of(" \t", 1);
    if (p == std::string::npos) return;
    size_t e = text.find_first_of(" \t\"<", p);
    std::string name = text.substr(p, e == std::string::npos ? std::string::npos : e - p);
    if (name != "include") return;
    size_t open = text.find_first_of("\"<", p);
    if (open == std::string::npos) throw IdlError(file_, line, "malformed #include");
    char close = text[open] == '"' ? '"' : '>';
    size_t end = text.find(close, open + 1);
    if (end == std::string::npos) throw IdlError(file_, line, "malformed #include");
    Token t;
    t.kind = Token::Kind::Include;
    t.text = text.substr(open + 1, end - open - 1);
    t.line = line;
    out.push_back(std::move(t));
  }

  void number(Token& t) {
    size_t b = i_;
    bool is_float = false;
    if (s_[i_] == '0' && (peek(1) == 'x' || peek(1) == 'X')) {
      i_ += 2;
      while (i_ < s_.size() && std::isxdigit(static_cast<unsigned char>(s_[i_]))) ++i_;
    } else {
      while (i_ < s_.size() && std::isdigit(static_cast<unsigned char>(s_[i_]))) ++i_;
      if (i_ < s_.size() && s_[i_] == '.') {
        is_float = true;
        ++i_;
        while (i_ < s_.size() && std::isdigit(static_cast<unsigned char>(s_[i_]))) ++i_;
      }
      if (i_ < s_.size() && (s_[i_] == 'e' || s_[i_] == 'E')) {
        is_float = true;
        ++i_;
        if (i_ < s_.size() && (s_[i_] == '+' || s_[i_] == '-')) ++i_;
        while (i_ < s_.size() && std::isdigit(static_cast<unsigned char>(s_[i_]))) ++i_;
      }
    }
    std::string lit = s_.substr(b, i_ - b);
    if (i_ < s_.size() && (std::isalnum(static_cast<unsigned char>(s_[i_])) || s_[i_] == '_'))
      throw IdlError(file_, line_, "malformed number '" + lit + s_[i_] + "' (fixed-point is not supported)");
    if (is_float) {
      t.kind = Token::Kind::Float;
      t.float_value = std::strtod(lit.c_str(), nullptr);
      return;
    }
    t.kind = Token::Kind::Int;
    int base = 10;
    const char* first = lit.data();
    if (lit.size() > 2 && (lit[1] == 'x' || lit[1] == 'X')) {
      base = 16;
      first += 2;
    } else if (lit.size() > 1 && lit[0] == '0') {
      base = 8;
      first += 1;
    }
    auto r = std::from_chars(first, lit.data() + lit.size(), t.int_value, base);
    if (r.ec != std::errc() || r.ptr != lit.data() + lit.size())
      throw IdlError(file_, line_, "integer literal '" + lit + "' is malformed or out of range");
    t.text = lit;
  }

  std::string quoted(char q) {
    int start = line_;
    ++i_;
    std::string v;
    while (true) {
      if (i_ >= s_.size() || s_[i_] == '\n') throw IdlError(file_, start, "unterminated literal");
      char c = s_[i_++];
      if (c == q) break;
      if (c != '\\') {
        v += c;
        continue;
      }
      if (i_ >= s_.size()) throw IdlError(file_, start, "unterminated literal");
      char e = s_[i_++];
      switch (e) {
        case 'n': v += '\n'; break;
        case 't': v += '\t'; break;
        case 'v': v += '\v'; break;
        case 'b': v += '\b'; break;
        case 'r': v += '\r'; break;
        case 'f': v += '\f'; break;
        case 'a': v += '\a'; break;
        case '0': case '1': case '2': case '3': case '4': case '5': case '6': case '7': {
          int val = e - '0';
          for (int k = 0; k < 2 && i_ < s_.size() && s_[i_] >= '0' && s_[i_] <= '7'; ++k)
            val = val * 8 + (s_[i_++] - '0');
          v += static_cast<char>(val);
          break;
        }
        case 'x': {
          int val = 0, k = 0;
          for (; k < 2 && i_ < s_.size() && std::isxdigit(static_cast<unsigned char>(s_[i_])); ++k) {
            char h = s_[i_++];
            val = val * 16 + (std::isdigit(static_cast<unsigned char>(h)) ? h - '0' : (std::tolower(h) - 'a' + 10));
          }
          if (k == 0) throw IdlError(file_, line_, "\\x without hex digits");
          v += static_cast<char>(val);
          break;
        }
        default: v += e; break;  // \\ \" \' \?
      }
    }
    return v;
  }

  const std::string& file_;
  const std::string& s_;
  size_t i_ = 0;
  int line_ = 1;
};

// The value of a constant expression while it is evaluated. Integers are kept as 64 bits plus a
// flag for literals beyond INT64_MAX, so `unsigned long long` constants keep their full range.
struct Num {
  enum class Kind : uint8_t { Int, Float, Bool, String, Char };
  Kind kind = Kind::Int;
  int64_t i = 0;
  bool big = false;  // i holds the bits of a uint64 >= 2^63
  double f = 0.0;
  bool b = false;
  std::string s;
  const Decl* single_const = nullptr;  // the expression was one constant's name
};

Num from_const(const Decl& d) {
  Num n;
  if (auto v = std::get_if<int64_t>(&d.value)) {
    n.i = *v;
  } else if (auto u = std::get_if<uint64_t>(&d.value)) {
    n.i = static_cast<int64_t>(*u);
    n.big = *u > static_cast<uint64_t>(std::numeric_limits<int64_t>::max());
  } else if (auto f = std::get_if<double>(&d.value)) {
    n.kind = Num::Kind::Float;
    n.f = *f;
  } else if (auto b = std::get_if<bool>(&d.value)) {
    n.kind = Num::Kind::Bool;
    n.b = *b;
  } else {
    n.kind = resolve(d.type).primitive == Primitive::Char ? Num::Kind::Char : Num::Kind::String;
    n.s = std::get<std::string>(d.value);
  }
  n.single_const = &d;
  return n;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Parser

class Parser {
 public:
  Parser(TypeRegistry& reg, const std::vector<msg::IdlFile>& files) : reg_(reg), files_(files) {}

  void parse_all() {
    for (const auto& f : files_) parse_file(f, "", 0);
  }

 private:
  struct Cursor {
    std::vector<Token> toks;
    size_t i = 0;
    std::string file;
    std::vector<std::string> scope;
  };

  static std::string base_name(const std::string& path) {
    size_t p = path.find_last_of("/\\");
    return p == std::string::npos ? path : path.substr(p + 1);
  }

  static bool ends_with_path(const std::string& path, const std::string& tail) {
    return path.size() > tail.size() && path.compare(path.size() - tail.size(), tail.size(), tail) == 0 &&
           (path[path.size() - tail.size() - 1] == '/' || path[path.size() - tail.size() - 1] == '\\');
  }

  // The file an #include names: the same path, else one path ending the other
  // ("idl/Common.idl" and "Common.idl"), else the same file name in another folder.
  const msg::IdlFile* include_target(const std::string& target) const {
    for (const auto& f : files_)
      if (f.name == target) return &f;
    for (const auto& f : files_)
      if (ends_with_path(f.name, target) || ends_with_path(target, f.name)) return &f;
    for (const auto& f : files_)
      if (base_name(f.name) == base_name(target)) return &f;
    return nullptr;
  }

  void parse_file(const msg::IdlFile& f, const std::string& from, int from_line) {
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

  // --- token helpers
  const Token& cur() const { return c_->toks[c_->i]; }
  const Token& ahead(size_t k) const {
    size_t j = std::min(c_->i + k, c_->toks.size() - 1);
    return c_->toks[j];
  }
  void next() {
    if (c_->i + 1 < c_->toks.size()) ++c_->i;
  }
  [[noreturn]] void fail(const std::string& problem, int line = 0) const {
    throw IdlError(c_->file, line > 0 ? line : cur().line, problem);
  }
  static std::string describe(const Token& t) {
    switch (t.kind) {
      case Token::Kind::End: return "end of file";
      case Token::Kind::String: return "string literal";
      case Token::Kind::Include: return "#include";
      default: return "'" + t.text + "'";
    }
  }
  bool is_punct(const char* p) const { return cur().kind == Token::Kind::Punct && cur().text == p; }
  bool is_word(const char* w) const { return cur().kind == Token::Kind::Ident && cur().text == w; }
  void expect(const char* p) {
    if (!is_punct(p)) fail(std::string("expected '") + p + "', found " + describe(cur()));
    next();
  }
  std::string identifier(const char* what) {
    if (cur().kind != Token::Kind::Ident) fail(std::string("expected ") + what + ", found " + describe(cur()));
    std::string s = cur().text;
    next();
    return s;
  }

  std::string scope_string() const {
    std::string s;
    for (const auto& m : c_->scope) s += (s.empty() ? "" : "::") + m;
    return s;
  }

  // --- definitions
  void definition() {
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

  // Skips annotations; returns the argument of @value(N) when present.
  std::optional<Num> annotations() {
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

  // Not yet visible to lookups: commit() registers it once complete, so a type cannot contain
  // itself (there is no recursion to guard against when decoding).
  std::unique_ptr<Decl> new_decl(Decl::Kind kind, const std::string& name, int line) {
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

  void commit(std::unique_ptr<Decl> d) {
    reg_.order_.push_back(d.get());
    reg_.by_name_.emplace(d->qualified, d.get());
    reg_.storage_.push_back(std::move(d));
  }

  void struct_def() {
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

  void enum_def() {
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

  void typedef_def() {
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

  void const_def() {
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

  ConstValue convert(const Num& v, Primitive p, const std::string& name, int line) {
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

  // --- types
  TypeSpec primitive(Primitive p) {
    TypeSpec t;
    t.kind = TypeSpec::Kind::Primitive;
    t.primitive = p;
    return t;
  }

  TypeSpec type_spec() {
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

  TypeSpec declarator_type(const TypeSpec& base) {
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

  Extent extent(bool array_dim) {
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

  std::string scoped_name() {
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

  // IDL scoping: a relative name is looked up in the current module, then each enclosing one.
  const Decl* lookup(const std::string& name) const {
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

  // --- constant expressions (IDL 4.2 section 7.4.1.4.4, without fixed-point)
  Num const_expr() { return or_expr(); }

  Num require_int(Num v, const char* op) {
    if (v.kind != Num::Kind::Int) fail(std::string("operator ") + op + " needs integer operands");
    v.single_const = nullptr;
    return v;
  }

  Num or_expr() {
    Num a = xor_expr();
    while (is_punct("|")) {
      next();
      Num b = require_int(xor_expr(), "|");
      a = require_int(a, "|");
      a.i |= b.i;
      a.big = a.big || b.big;
    }
    return a;
  }
  Num xor_expr() {
    Num a = and_expr();
    while (is_punct("^")) {
      next();
      Num b = require_int(and_expr(), "^");
      a = require_int(a, "^");
      a.i ^= b.i;
      a.big = a.big || b.big;
    }
    return a;
  }
  Num and_expr() {
    Num a = shift_expr();
    while (is_punct("&")) {
      next();
      Num b = require_int(shift_expr(), "&");
      a = require_int(a, "&");
      a.i &= b.i;
    }
    return a;
  }
  bool at_shift(const char* c) const {
    const Token& n = ahead(1);
    return is_punct(c) && n.kind == Token::Kind::Punct && n.text == c && n.pos == cur().pos + 1;
  }
  Num shift_expr() {
    Num a = add_expr();
    while (at_shift("<") || at_shift(">")) {
      bool left = is_punct("<");
      next();
      next();
      Num b = require_int(add_expr(), left ? "<<" : ">>");
      a = require_int(a, left ? "<<" : ">>");
      if (b.i < 0 || b.i >= 64) fail("shift count out of range");
      uint64_t u = static_cast<uint64_t>(a.i);
      a.i = static_cast<int64_t>(left ? u << b.i : u >> b.i);
    }
    return a;
  }
  Num add_expr() {
    Num a = mul_expr();
    while (is_punct("+") || is_punct("-")) {
      bool plus = is_punct("+");
      next();
      Num b = mul_expr();
      a = arith(a, b, plus ? '+' : '-');
    }
    return a;
  }
  Num mul_expr() {
    Num a = unary_expr();
    while (is_punct("*") || is_punct("/") || is_punct("%")) {
      char op = cur().text[0];
      next();
      Num b = unary_expr();
      a = arith(a, b, op);
    }
    return a;
  }
  Num arith(Num a, Num b, char op) {
    if (a.kind == Num::Kind::Float || b.kind == Num::Kind::Float) {
      auto as_f = [&](const Num& n) {
        if (n.kind == Num::Kind::Float) return n.f;
        if (n.kind != Num::Kind::Int) fail(std::string("operator ") + op + " needs numbers");
        return n.big ? static_cast<double>(static_cast<uint64_t>(n.i)) : static_cast<double>(n.i);
      };
      Num r;
      r.kind = Num::Kind::Float;
      double x = as_f(a), y = as_f(b);
      if (op == '%') fail("operator % needs integer operands");
      r.f = op == '+' ? x + y : op == '-' ? x - y : op == '*' ? x * y : x / y;
      return r;
    }
    const char ops[2] = {op, '\0'};
    a = require_int(a, ops);
    b = require_int(b, ops);
    // Wrapping unsigned arithmetic: the same bits as two's complement for + - *.
    uint64_t x = static_cast<uint64_t>(a.i), y = static_cast<uint64_t>(b.i);
    Num r;
    r.big = a.big || b.big;
    switch (op) {
      case '+': r.i = static_cast<int64_t>(x + y); break;
      case '-': r.i = static_cast<int64_t>(x - y); break;
      case '*': r.i = static_cast<int64_t>(x * y); break;
      default:
        if (b.i == 0) fail("division by zero in a constant expression");
        r.i = op == '/' ? a.i / b.i : a.i % b.i;
    }
    return r;
  }
  Num unary_expr() {
    if (is_punct("-") || is_punct("+") || is_punct("~")) {
      char op = cur().text[0];
      next();
      Num v = unary_expr();
      v.single_const = nullptr;
      if (op == '+') return v;
      if (v.kind == Num::Kind::Float && op == '-') {
        v.f = -v.f;
        return v;
      }
      v = require_int(v, op == '-' ? "-" : "~");
      v.i = op == '-' ? static_cast<int64_t>(0 - static_cast<uint64_t>(v.i)) : ~v.i;
      return v;
    }
    return primary_expr();
  }
  Num primary_expr() {
    Num v;
    const Token& t = cur();
    switch (t.kind) {
      case Token::Kind::Int:
        v.i = static_cast<int64_t>(t.int_value);
        v.big = t.int_value > static_cast<uint64_t>(std::numeric_limits<int64_t>::max());
        next();
        return v;
      case Token::Kind::Float:
        v.kind = Num::Kind::Float;
        v.f = t.float_value;
        next();
        return v;
      case Token::Kind::String:
        v.kind = Num::Kind::String;
        while (cur().kind == Token::Kind::String) {  // "a" "b" is "ab"
          v.s += cur().text;
          next();
        }
        return v;
      case Token::Kind::Char:
        v.kind = Num::Kind::Char;
        v.s = t.text;
        next();
        return v;
      default: break;
    }
    if (is_punct("(")) {
      next();
      v = const_expr();
      v.single_const = nullptr;
      expect(")");
      return v;
    }
    if (is_word("TRUE") || is_word("FALSE")) {
      v.kind = Num::Kind::Bool;
      v.b = is_word("TRUE");
      next();
      return v;
    }
    if (t.kind == Token::Kind::Ident || is_punct("::")) {
      int line = cur().line;
      std::string name = scoped_name();
      const Decl* d = lookup(name);
      if (!d || d->kind != Decl::Kind::Const) fail("'" + name + "' is not a known constant", line);
      return from_const(*d);
    }
    fail("expected a constant expression, found " + describe(t));
  }

  TypeRegistry& reg_;
  const std::vector<msg::IdlFile>& files_;
  std::map<std::string, int> state_;  // file name -> 1 while being read, 2 when done
  Cursor* c_ = nullptr;
};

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

// ---------------------------------------------------------------------------------------------
// omgidl schema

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
