#include "idl_lexer.hpp"

#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <limits>

#include "milepost/common/idl_reflection.hpp"

namespace milepost::idl {

std::vector<Token> Lexer::run() {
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

void Lexer::directive(std::vector<Token>& out) {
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

void Lexer::number(Token& t) {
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

std::string Lexer::quoted(char q) {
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

}  // namespace milepost::idl
