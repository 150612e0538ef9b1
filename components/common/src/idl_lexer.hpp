#pragma once
// The IDL lexer: text to tokens (preprocessor lines, literals, punctuation).
#include <cstdint>
#include <string>
#include <vector>

namespace milepost::idl {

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

  std::vector<Token> run();

 private:
  char peek(size_t k) const { return i_ + k < s_.size() ? s_[i_ + k] : '\0'; }

  // Preprocessor lines: #include becomes a token; include guards and #pragma are ignored.
  void directive(std::vector<Token>& out);
  void number(Token& t);
  std::string quoted(char q);
  const std::string& file_;
  const std::string& s_;
  size_t i_ = 0;
  int line_ = 1;
};

}  // namespace milepost::idl
