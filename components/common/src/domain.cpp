#include "milepost/common/domain.hpp"

#include <cerrno>
#include <cstdlib>

#include "milepost/common/config.hpp"

namespace milepost {
namespace {
int parse_domain(const char* text, const std::string& origin) {
  const std::string s(text);
  errno = 0;
  char* end = nullptr;
  long v = std::strtol(s.c_str(), &end, 10);
  if (s.empty() || end != s.c_str() + s.size() || errno == ERANGE || v < 0 || v > kMaxDomainId) {
    throw config::ConfigError("<environment>", 0, origin,
                              "'" + s + "' is not a domain id, allowed 0 .. " +
                                  std::to_string(kMaxDomainId));
  }
  return static_cast<int>(v);
}
}  // namespace

int resolve_domain_id(const char* milepost_domain_id, const char* ros_domain_id,
                      std::optional<int> explicit_id) {
  if (explicit_id) {
    if (*explicit_id < 0 || *explicit_id > kMaxDomainId) {
      throw config::ConfigError("<command line>", 0, "--domain",
                                std::to_string(*explicit_id) + " is not a domain id, allowed 0 .. " +
                                    std::to_string(kMaxDomainId));
    }
    return *explicit_id;
  }
  if (milepost_domain_id != nullptr && *milepost_domain_id != '\0') {
    return parse_domain(milepost_domain_id, "MILEPOST_DOMAIN_ID");
  }
  if (ros_domain_id != nullptr && *ros_domain_id != '\0') {
    return parse_domain(ros_domain_id, "ROS_DOMAIN_ID");
  }
  return 0;
}

int resolve_domain_id(std::optional<int> explicit_id) {
  return resolve_domain_id(std::getenv("MILEPOST_DOMAIN_ID"), std::getenv("ROS_DOMAIN_ID"),
                           explicit_id);
}

}  // namespace milepost
