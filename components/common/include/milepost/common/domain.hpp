#pragma once
// DDS domain selection: MILEPOST_DOMAIN_ID, then ROS_DOMAIN_ID (so a deployment beside ROS 2
// shares its domain by default), then 0.
#include <optional>
#include <string>

namespace milepost {

constexpr int kMaxDomainId = 232;  // the highest id the RTPS port mapping allows

// Resolves the domain id. `explicit_id` (a --domain flag) wins over the environment.
// Throws config::ConfigError naming the variable when a value is not an integer in 0..232.
int resolve_domain_id(std::optional<int> explicit_id = std::nullopt);

// Same rules, with the environment passed in (for tests): nullptr = unset.
int resolve_domain_id(const char* milepost_domain_id, const char* ros_domain_id,
                      std::optional<int> explicit_id = std::nullopt);

}  // namespace milepost
