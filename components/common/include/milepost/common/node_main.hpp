#pragma once
// The main() of every node: the shared command line (--config, --set, --print-config, --domain,
// --log-level, --help listing every configuration key with its default and allowed values),
// clean shutdown on SIGINT/SIGTERM, and the project's exit codes (2 for bad configuration or
// usage, 1 for a runtime error, 0 for a clean stop).
#include <functional>
#include <iostream>
#include <optional>
#include <string>

#include "milepost/common/cli.hpp"
#include "milepost/common/config.hpp"
#include "milepost/common/log.hpp"
#include "milepost/common/node.hpp"
#include "milepost/common/shutdown.hpp"

namespace milepost {

struct NodeMainSpec {
  std::string program;    // "milepost-eskf"
  std::string component;  // "eskf": the node (participant) name and log tag
  std::string summary;
  // Extra options of this node beyond the shared ones (optional).
  std::function<void(cli::ArgParser&)> extra_options;
  // Sees discovery events of the node's participant (optional, not owned).
  eprosima::fastdds::dds::DomainParticipantListener* listener = nullptr;
};

namespace detail {
void add_node_options(cli::ArgParser& args);
// Applies --log-level/MILEPOST_LOG_LEVEL; returns the --domain value if given.
std::optional<int> apply_node_options(const cli::ArgParser& args);
}  // namespace detail

template <typename Config>
int run_node(int argc, char** argv, const NodeMainSpec& spec,
             const std::function<int(Node&, const Config&, const cli::ArgParser&)>& body) {
  return cli::run_main(spec.program, [&]() -> int {
    cli::ArgParser args(spec.program, spec.summary);
    detail::add_node_options(args);
    if (spec.extra_options) spec.extra_options(args);
    std::string keys = "configuration keys (YAML file via --config, or --set key=value):\n";
    for (const auto& line : config::describe(Config{})) keys += "  " + line + "\n";
    args.epilog(keys +
                "\nenvironment: MILEPOST_DOMAIN_ID (then ROS_DOMAIN_ID), MILEPOST_DDS_PROFILE, "
                "MILEPOST_LOG_LEVEL");
    if (!args.parse(argc, argv)) return 0;
    const std::optional<int> domain = detail::apply_node_options(args);
    const std::string name = args.get_optional("name").value_or(spec.component);
    log::set_component(name);
    const Config cfg = config::load<Config>(args.get_optional("config").value_or(""),
                                            args.get_all("set"));
    if (args.has("print-config")) {
      for (const auto& line : config::describe(cfg)) std::cout << line << "\n";
      return 0;
    }
    shutdown::install();
    NodeOptions options;
    options.domain_id = domain;
    options.listener = spec.listener;
    Node node(name, options);
    return body(node, cfg, args);
  });
}

}  // namespace milepost
