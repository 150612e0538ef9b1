#include "milepost/common/config.hpp"

#include <fstream>
#include <sstream>

namespace milepost::config {
namespace {
std::string format(const std::string& file, int line, const std::string& key,
                   const std::string& problem) {
  std::string where = file.empty() ? "<config>" : file;
  if (line > 0) where += ":" + std::to_string(line);
  return "config error: " + where + ": key '" + key + "': " + problem;
}
}  // namespace

ConfigError::ConfigError(std::string file, int line, std::string key, std::string problem)
    : std::runtime_error(format(file, line, key, problem)),
      file_(std::move(file)),
      key_(std::move(key)),
      problem_(std::move(problem)),
      line_(line) {}

namespace detail {
std::string scalar_text(const YAML::Node& node) {
  if (node.IsScalar()) return node.Scalar();
  if (node.IsSequence()) return "a list";
  if (node.IsMap()) return "a map";
  return "nothing";
}

std::string type_error(const YAML::Node& node, const char* expected) {
  std::string got = node.IsScalar() ? "'" + node.Scalar() + "'" : scalar_text(node);
  return std::string("must be ") + expected + ", got " + got;
}
}  // namespace detail

YAML::Node parse_yaml(const std::string& text, const std::string& file) {
  try {
    return YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    throw ConfigError(file, e.mark.line + 1, "(syntax)", e.msg);
  }
}

YAML::Node load_yaml_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ConfigError(path, 0, "(file)", "cannot open the file");
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_yaml(ss.str(), path);
}

}  // namespace milepost::config
