#include "milepost/common/cli.hpp"

#include <gtest/gtest.h>

namespace milepost::cli {
namespace {

ArgParser parser() {
  ArgParser a("prog", "does things");
  a.option("rate", "HZ", "rate", "10").option("set", "K=V", "override", std::nullopt, true).flag("json", "json out");
  a.positional("FILE", "input").positional("MORE", "more inputs", false, true);
  return a;
}

TEST(Cli, ParsesOptionsFlagsAndPositionals) {
  auto a = parser();
  ASSERT_TRUE(a.parse({"in.mcap", "--rate=20", "--json", "--set", "a=1", "--set", "b=2", "x", "y"}));
  EXPECT_DOUBLE_EQ(a.get_double("rate"), 20.0);
  EXPECT_TRUE(a.has("json"));
  EXPECT_EQ(a.get_all("set"), (std::vector<std::string>{"a=1", "b=2"}));
  EXPECT_EQ(a.positionals(), (std::vector<std::string>{"in.mcap", "x", "y"}));
}

TEST(Cli, DefaultsApply) {
  auto a = parser();
  ASSERT_TRUE(a.parse({"f"}));
  EXPECT_EQ(a.get("rate"), "10");
  EXPECT_FALSE(a.has("json"));
}

TEST(Cli, BadCommandLinesAreUsageErrors) {
  auto a = parser();
  EXPECT_THROW(a.parse({"f", "--nope"}), UsageError);
  EXPECT_THROW(a.parse({"f", "--rate"}), UsageError);
  EXPECT_THROW(a.parse({"f", "--rate", "1", "--rate", "2"}), UsageError);
  EXPECT_THROW(a.parse({"f", "--json=1"}), UsageError);
  EXPECT_THROW(a.parse(std::vector<std::string>{}), UsageError);
  ASSERT_TRUE(a.parse({"f", "--rate", "fast"}));
  EXPECT_THROW(a.get_double("rate"), UsageError);
}

TEST(Cli, HelpListsEveryOption) {
  const auto h = parser().help();
  for (const char* s : {"usage: prog", "--rate HZ", "(default: 10)", "--json", "FILE", "[MORE...]"}) {
    EXPECT_NE(h.find(s), std::string::npos) << s;
  }
}

TEST(Cli, RunMainMapsErrorsToExitCodes) {
  EXPECT_EQ(run_main("p", [] { return 0; }), 0);
  EXPECT_EQ(run_main("p", []() -> int { throw UsageError("bad"); }), 2);
  EXPECT_EQ(run_main("p", []() -> int { throw std::runtime_error("boom"); }), 1);
}

}  // namespace
}  // namespace milepost::cli
