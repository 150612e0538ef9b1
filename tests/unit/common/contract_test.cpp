// The topic contract, the IDL and the README's topic table say the same thing.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include <milepost/msg/pubsub_types.hpp>

#include "milepost/common/idl_reflection.hpp"
#include "milepost/common/topics.hpp"

namespace milepost {
namespace {

std::string read(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(Contract, EveryTopicTypeIsAStructOfTheIdl) {
  const auto& registry = idl::TypeRegistry::builtin();
  for (const auto& t : system_topics()) {
    const idl::Decl* d = registry.find(t.type);
    ASSERT_NE(d, nullptr) << t.name << ": " << t.type << " is not in idl/";
    EXPECT_EQ(d->kind, idl::Decl::Kind::Struct) << t.type;
    // Every topic type carries a header as its first member (stamps come from sensor time).
    ASSERT_FALSE(d->members.empty());
    EXPECT_EQ(d->members.front().name, "header") << t.type;
  }
}

TEST(Contract, GeneratedTypeNamesMatchTheContract) {
  EXPECT_STREQ(msg::TypeSupport<msg::PointCloud>::name, find_topic(topics::kLidarPoints)->type.c_str());
  EXPECT_EQ(std::string(msg::PointCloudPubSubType().getName()), find_topic(topics::kLidarPoints)->type);
  EXPECT_EQ(std::string(msg::PvaPubSubType().getName()), find_topic(topics::kEskf)->type);
  EXPECT_EQ(std::string(msg::DiagnosticsPubSubType().getName()), find_topic(topics::kDiagnostics)->type);
}

TEST(Contract, TopicNamesFollowTheNamespaces) {
  for (const auto& t : system_topics()) {
    const bool ok = t.name == "/diagnostics" || t.name.rfind("/sensors/", 0) == 0 ||
                    t.name.rfind("/vehicle/", 0) == 0 || t.name.rfind("/localization/", 0) == 0 ||
                    t.name.rfind("/ground_truth/", 0) == 0;
    EXPECT_TRUE(ok) << t.name;
    EXPECT_GT(t.rate_hz, 0.0) << t.name;
  }
}

TEST(Contract, ReadmeTopicTableMatchesTheContract) {
  const std::string readme = read(std::string(MILEPOST_SOURCE_DIR) + "/README.md");
  const auto begin = readme.find("<!-- topic-table -->\n");
  const auto end = readme.find("<!-- /topic-table -->");
  ASSERT_NE(begin, std::string::npos);
  ASSERT_NE(end, std::string::npos);
  const std::string table = readme.substr(begin + 21, end - begin - 21);
  EXPECT_EQ(table, contract_markdown()) << "update the README table with `milepost-topic contract`";
}

}  // namespace
}  // namespace milepost
