#include "milepost/common/domain.hpp"

#include <gtest/gtest.h>

#include "milepost/common/config.hpp"

namespace milepost {
namespace {

TEST(Domain, MilepostVariableWinsOverRos) {
  EXPECT_EQ(resolve_domain_id("12", "34"), 12);
  EXPECT_EQ(resolve_domain_id(nullptr, "34"), 34);
  EXPECT_EQ(resolve_domain_id("", "34"), 34);
  EXPECT_EQ(resolve_domain_id(nullptr, nullptr), 0);
}

TEST(Domain, ExplicitIdWins) { EXPECT_EQ(resolve_domain_id("12", "34", 7), 7); }

TEST(Domain, InvalidValuesNameTheVariable) {
  try {
    resolve_domain_id("abc", nullptr);
    FAIL();
  } catch (const config::ConfigError& e) {
    EXPECT_EQ(e.key(), "MILEPOST_DOMAIN_ID");
    EXPECT_NE(std::string(e.what()).find("0 .. 232"), std::string::npos);
  }
  EXPECT_THROW(resolve_domain_id(nullptr, "233"), config::ConfigError);
  EXPECT_THROW(resolve_domain_id("-1", nullptr), config::ConfigError);
  EXPECT_THROW(resolve_domain_id(nullptr, nullptr, 300), config::ConfigError);
  EXPECT_EQ(resolve_domain_id("232", nullptr), 232);
}

}  // namespace
}  // namespace milepost
