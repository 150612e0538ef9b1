#pragma once
// The IDL parser: tokens to the declarations of a TypeRegistry. Its constant expressions are
// in idl_const_expr.cpp.
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "idl_lexer.hpp"
#include "milepost/common/idl_reflection.hpp"

namespace milepost::idl {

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

// A constant declaration as the value of an expression.
Num from_const(const Decl& d);

class Parser {
 public:
  Parser(TypeRegistry& reg, const std::vector<msg::IdlFile>& files) : reg_(reg), files_(files) {}

  void parse_all();

 private:
  struct Cursor {
    std::vector<Token> toks;
    size_t i = 0;
    std::string file;
    std::vector<std::string> scope;
  };

  static std::string base_name(const std::string& path);
  static bool ends_with_path(const std::string& path, const std::string& tail);

  // The file an #include names: the same path, else one path ending the other
  // ("idl/Common.idl" and "Common.idl"), else the same file name in another folder.
  const msg::IdlFile* include_target(const std::string& target) const;
  void parse_file(const msg::IdlFile& f, const std::string& from, int from_line);

  // --- token helpers
  const Token& cur() const { return c_->toks[c_->i]; }
  const Token& ahead(size_t k) const;
  void next();
  [[noreturn]] void fail(const std::string& problem, int line = 0) const;
  static std::string describe(const Token& t);
  bool is_punct(const char* p) const { return cur().kind == Token::Kind::Punct && cur().text == p; }
  bool is_word(const char* w) const { return cur().kind == Token::Kind::Ident && cur().text == w; }
  void expect(const char* p);
  std::string identifier(const char* what);
  std::string scope_string() const;

  // --- definitions
  void definition();

  // Skips annotations; returns the argument of @value(N) when present.
  std::optional<Num> annotations();

  // Not yet visible to lookups: commit() registers it once complete, so a type cannot contain
  // itself (there is no recursion to guard against when decoding).
  std::unique_ptr<Decl> new_decl(Decl::Kind kind, const std::string& name, int line);
  void commit(std::unique_ptr<Decl> d);
  void struct_def();
  void enum_def();
  void typedef_def();
  void const_def();
  ConstValue convert(const Num& v, Primitive p, const std::string& name, int line);

  // --- types
  TypeSpec primitive(Primitive p);
  TypeSpec type_spec();
  TypeSpec declarator_type(const TypeSpec& base);
  Extent extent(bool array_dim);
  std::string scoped_name();

  // IDL scoping: a relative name is looked up in the current module, then each enclosing one.
  const Decl* lookup(const std::string& name) const;

  // --- constant expressions (IDL 4.2 section 7.4.1.4.4, without fixed-point)
  Num const_expr() { return or_expr(); }

  Num require_int(Num v, const char* op);
  Num or_expr();
  Num xor_expr();
  Num and_expr();
  bool at_shift(const char* c) const;
  Num shift_expr();
  Num add_expr();
  Num mul_expr();
  Num arith(Num a, Num b, char op);
  Num unary_expr();
  Num primary_expr();
  TypeRegistry& reg_;
  const std::vector<msg::IdlFile>& files_;
  std::map<std::string, int> state_;  // file name -> 1 while being read, 2 when done
  Cursor* c_ = nullptr;
};

}  // namespace milepost::idl
