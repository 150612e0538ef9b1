#include "milepost/common/text.hpp"

#include <gtest/gtest.h>

#include <string>

namespace milepost::text {
namespace {

TEST(JsonString, EscapesQuotesBackslashesAndControlCharacters) {
  EXPECT_EQ(json_string("plain"), "\"plain\"");
  EXPECT_EQ(json_string("a\"b\\c"), "\"a\\\"b\\\\c\"");
  EXPECT_EQ(json_string("line\nnext\ttab\rret"), "\"line\\nnext\\ttab\\rret\"");
  EXPECT_EQ(json_string(std::string("nul\0bell\x07", 9)), "\"nul\\u0000bell\\u0007\"");
  EXPECT_EQ(json_string("del\x7f"), "\"del\\u007f\"");
  EXPECT_EQ(json_string(""), "\"\"");
}

// JSON must be UTF-8: valid sequences pass as they are, a byte that starts none becomes the
// Latin-1 code point of the byte.
TEST(JsonString, KeepsUtf8AndEscapesBytesThatAreNot) {
  EXPECT_EQ(json_string("stra\xc3\x9f" "e \xe2\x86\x92 \xf0\x9f\x9a\x9a"), "\"stra\xc3\x9f" "e \xe2\x86\x92 \xf0\x9f\x9a\x9a\"");
  EXPECT_EQ(json_string("\xff"), "\"\\u00ff\"");
  EXPECT_EQ(json_string("\xc3"), "\"\\u00c3\"");         // truncated sequence
  EXPECT_EQ(json_string("\xe2\x86" "x"), "\"\\u00e2\\u0086x\"");  // broken sequence
}

TEST(Utf8Length, CountsSequencesAndRefusesMalformedOnes) {
  EXPECT_EQ(utf8_length("a", 0), 1u);
  EXPECT_EQ(utf8_length("\xc3\x9f", 0), 2u);
  EXPECT_EQ(utf8_length("\xe2\x86\x92", 0), 3u);
  EXPECT_EQ(utf8_length("\xf0\x9f\x9a\x9a", 0), 4u);
  EXPECT_EQ(utf8_length("\x9f", 0), 0u);
  EXPECT_EQ(utf8_length("\xe2\x86", 0), 0u);
}

}  // namespace
}  // namespace milepost::text
