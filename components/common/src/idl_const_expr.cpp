// The IDL parser's constant expressions (IDL 4.2 section 7.4.1.4.4, without fixed-point).
#include <cmath>
#include <limits>

#include "idl_parser.hpp"

namespace milepost::idl {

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

Num Parser::require_int(Num v, const char* op) {
  if (v.kind != Num::Kind::Int) fail(std::string("operator ") + op + " needs integer operands");
  v.single_const = nullptr;
  return v;
}

Num Parser::or_expr() {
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

Num Parser::xor_expr() {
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

Num Parser::and_expr() {
  Num a = shift_expr();
  while (is_punct("&")) {
    next();
    Num b = require_int(shift_expr(), "&");
    a = require_int(a, "&");
    a.i &= b.i;
  }
  return a;
}

bool Parser::at_shift(const char* c) const {
  const Token& n = ahead(1);
  return is_punct(c) && n.kind == Token::Kind::Punct && n.text == c && n.pos == cur().pos + 1;
}

Num Parser::shift_expr() {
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

Num Parser::add_expr() {
  Num a = mul_expr();
  while (is_punct("+") || is_punct("-")) {
    bool plus = is_punct("+");
    next();
    Num b = mul_expr();
    a = arith(a, b, plus ? '+' : '-');
  }
  return a;
}

Num Parser::mul_expr() {
  Num a = unary_expr();
  while (is_punct("*") || is_punct("/") || is_punct("%")) {
    char op = cur().text[0];
    next();
    Num b = unary_expr();
    a = arith(a, b, op);
  }
  return a;
}

Num Parser::arith(Num a, Num b, char op) {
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

Num Parser::unary_expr() {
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

Num Parser::primary_expr() {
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

}  // namespace milepost::idl
