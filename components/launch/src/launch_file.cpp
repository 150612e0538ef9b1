#include "milepost/launch/launch_file.hpp"

#include <sys/stat.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <cstdlib>
#include <filesystem>
#include <set>
#include <stdexcept>

#include "milepost/common/config.hpp"

namespace milepost::launch {
namespace fs = std::filesystem;
using config::ConfigError;

namespace {

int line_of(const YAML::Node& node) { return node.Mark().line + 1; }

bool is_executable_file(const fs::path& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode) && ::access(path.c_str(), X_OK) == 0;
}

void replace_all(std::string& text, const std::string& from, const std::string& to) {
  for (size_t pos = text.find(from); pos != std::string::npos; pos = text.find(from, pos + to.size())) {
    text.replace(pos, from.size(), to);
  }
}

bool valid_name(const std::string& name) {
  if (name.empty()) return false;
  for (char c : name) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '-';
    if (!ok) return false;
  }
  return true;
}

// Reads one launch file; holds what every message needs (the file) and every expansion needs.
class Reader {
 public:
  Reader(std::string file, std::string launch_dir, std::string bin_dir)
      : file_(std::move(file)), launch_dir_(std::move(launch_dir)), bin_dir_(std::move(bin_dir)) {}

  LaunchFile read(const YAML::Node& root) {
    LaunchFile out;
    out.path = file_;
    out.dir = launch_dir_;
    if (!root.IsDefined() || root.IsNull()) {
      throw ConfigError(file_, 0, "processes", "the launch file is empty; it needs a processes list");
    }
    if (!root.IsMap()) throw ConfigError(file_, line_of(root), "(top level)", "must be a map of keys");
    bool have_processes = false;
    std::set<std::string> seen;
    for (auto it = root.begin(); it != root.end(); ++it) {
      const std::string key = key_text(it->first, "", seen);
      const YAML::Node& value = it->second;
      if (key == "stop_timeout_s") {
        out.stop_timeout_s = non_negative(value, key);
      } else if (key == "environment") {
        out.environment = environment(value, key);
      } else if (key == "processes") {
        have_processes = true;
        read_processes(value, out);
      } else {
        throw ConfigError(file_, line_of(it->first), key,
                          "unknown key; known keys: stop_timeout_s, environment, processes");
      }
    }
    if (!have_processes) {
      throw ConfigError(file_, line_of(root), "processes", "missing; the launch file needs a processes list");
    }
    return out;
  }

 private:
  void read_processes(const YAML::Node& list, LaunchFile& out) {
    if (!list.IsSequence()) {
      throw ConfigError(file_, line_of(list), "processes", config::detail::type_error(list, "a list"));
    }
    if (list.size() == 0) {
      throw ConfigError(file_, line_of(list), "processes", "is empty; list at least one process");
    }
    std::map<std::string, int> first_line;
    for (size_t i = 0; i < list.size(); ++i) {
      ProcessSpec p = read_process(list[i], i);
      const YAML::Node name_node = list[i]["name"];
      auto [it, inserted] = first_line.emplace(p.name, line_of(name_node));
      if (!inserted) {
        throw ConfigError(file_, line_of(name_node), p.name + ".name",
                          "duplicate process name '" + p.name + "' (first used at line " +
                              std::to_string(it->second) + ")");
      }
      out.processes.push_back(std::move(p));
    }
  }

  ProcessSpec read_process(const YAML::Node& entry, size_t index) {
    std::string where = "processes[" + std::to_string(index) + "]";
    if (!entry.IsMap()) {
      throw ConfigError(file_, line_of(entry), where, config::detail::type_error(entry, "a map of keys"));
    }
    ProcessSpec p;
    p.line = line_of(entry);
    if (const YAML::Node name = entry["name"]) {
      p.name = string(name, where + ".name");
      if (!valid_name(p.name)) {
        throw ConfigError(file_, line_of(name), where + ".name",
                          "'" + p.name + "' is not a valid name; use letters, digits, '_' and '-'");
      }
      where = p.name;
    } else {
      throw ConfigError(file_, p.line, where + ".name", "missing; every process needs a name");
    }

    std::set<std::string> seen;
    bool have_executable = false;
    for (auto it = entry.begin(); it != entry.end(); ++it) {
      const std::string key = key_text(it->first, where + ".", seen);
      const std::string full = where + "." + key;
      const YAML::Node& value = it->second;
      if (key == "name") {
        // read above
      } else if (key == "executable") {
        have_executable = true;
        p.executable = resolve_executable(expand(string(value, full)), value, full);
      } else if (key == "args") {
        p.args = string_list(value, full);
        for (auto& a : p.args) a = expand(a);
      } else if (key == "config") {
        p.config = resolve_config(expand(string(value, full)), value, full);
      } else if (key == "set") {
        p.overrides = overrides(value, full);
      } else if (key == "environment") {
        p.environment = environment(value, full);
      } else if (key == "restart") {
        const std::string policy = string(value, full);
        if (policy == "never") {
          p.restart = RestartPolicy::Never;
        } else if (policy == "on-failure") {
          p.restart = RestartPolicy::OnFailure;
        } else {
          throw ConfigError(file_, line_of(value), full,
                            "'" + policy + "' is not allowed, allowed one of never, on-failure");
        }
      } else if (key == "max_restarts") {
        p.max_restarts = non_negative_int(value, full);
      } else if (key == "restart_delay_s") {
        p.restart_delay_s = non_negative(value, full);
      } else if (key == "required") {
        p.required = boolean(value, full);
      } else if (key == "start_delay_s") {
        p.start_delay_s = non_negative(value, full);
      } else {
        throw ConfigError(file_, line_of(it->first), full,
                          "unknown key; known keys: name, executable, args, config, set, environment, "
                          "restart, max_restarts, restart_delay_s, required, start_delay_s");
      }
    }
    if (!have_executable) {
      throw ConfigError(file_, p.line, where + ".executable", "missing; every process needs an executable");
    }
    return p;
  }

  // A map key as text, refusing non-scalar and repeated keys.
  std::string key_text(const YAML::Node& key, const std::string& prefix, std::set<std::string>& seen) {
    if (!key.IsScalar()) throw ConfigError(file_, line_of(key), prefix + "?", "a key must be a plain word");
    if (!seen.insert(key.Scalar()).second) {
      throw ConfigError(file_, line_of(key), prefix + key.Scalar(), "given twice");
    }
    return key.Scalar();
  }

  template <typename V>
  V value_of(const YAML::Node& node, const std::string& key) {
    std::string err;
    V v = config::detail::ValueTraits<V>::parse(node, err);
    if (!err.empty()) throw ConfigError(file_, line_of(node), key, err);
    return v;
  }
  std::string string(const YAML::Node& n, const std::string& key) { return value_of<std::string>(n, key); }
  bool boolean(const YAML::Node& n, const std::string& key) { return value_of<bool>(n, key); }
  double non_negative(const YAML::Node& n, const std::string& key) {
    const double v = value_of<double>(n, key);
    if (v < 0.0) throw ConfigError(file_, line_of(n), key, "out of range, allowed >= 0");
    return v;
  }
  int non_negative_int(const YAML::Node& n, const std::string& key) {
    const int v = value_of<int>(n, key);
    if (v < 0) throw ConfigError(file_, line_of(n), key, "out of range, allowed >= 0");
    return v;
  }
  std::vector<std::string> string_list(const YAML::Node& n, const std::string& key) {
    return value_of<std::vector<std::string>>(n, key);
  }

  std::map<std::string, std::string> environment(const YAML::Node& map, const std::string& key) {
    if (!map.IsMap()) {
      throw ConfigError(file_, line_of(map), key, config::detail::type_error(map, "a map of NAME: value"));
    }
    std::map<std::string, std::string> env;
    std::set<std::string> seen;
    for (auto it = map.begin(); it != map.end(); ++it) {
      const std::string name = key_text(it->first, key + ".", seen);
      if (name.find('=') != std::string::npos) {
        throw ConfigError(file_, line_of(it->first), key + "." + name,
                          "an environment variable name cannot contain '='");
      }
      env[name] = expand(string(it->second, key + "." + name));
    }
    return env;
  }

  std::vector<std::string> overrides(const YAML::Node& map, const std::string& key) {
    if (!map.IsMap()) {
      throw ConfigError(file_, line_of(map), key, config::detail::type_error(map, "a map of key: value"));
    }
    std::vector<std::string> out;
    std::set<std::string> seen;
    for (auto it = map.begin(); it != map.end(); ++it) {
      const std::string name = key_text(it->first, key + ".", seen);
      const YAML::Node& value = it->second;
      std::string text;
      if (value.IsScalar()) {
        text = value.Scalar();
      } else if (value.IsSequence()) {
        // A list goes to the node as YAML flow text, which its config loader reads back.
        string_list(value, key + "." + name);
        YAML::Emitter emitter;
        emitter << YAML::Flow << value;
        text = emitter.c_str();
      } else {
        throw ConfigError(file_, line_of(value), key + "." + name,
                          config::detail::type_error(value, "a value or a list of values"));
      }
      out.push_back(name + "=" + expand(text));
    }
    return out;
  }

  std::string expand(std::string text) const {
    replace_all(text, "${LAUNCH_DIR}", launch_dir_);
    replace_all(text, "${BIN_DIR}", bin_dir_);
    // ${env:NAME} and ${env:NAME:-default}: the launcher's environment, so one graph can be
    // pointed at another recording or map without editing it.
    for (size_t at = text.find("${env:"); at != std::string::npos; at = text.find("${env:", at)) {
      const size_t end = text.find('}', at);
      if (end == std::string::npos) break;
      std::string spec = text.substr(at + 6, end - at - 6), fallback;
      const size_t dash = spec.find(":-");
      if (dash != std::string::npos) {
        fallback = spec.substr(dash + 2);
        spec = spec.substr(0, dash);
      }
      const char* value = std::getenv(spec.c_str());
      const std::string replacement = value && *value ? std::string(value) : fallback;
      text.replace(at, end - at + 1, replacement);
      at += replacement.size();
    }
    return text;
  }

  std::string resolve_executable(const std::string& exe, const YAML::Node& node, const std::string& key) {
    if (exe.empty()) throw ConfigError(file_, line_of(node), key, "is empty");
    if (exe.find('/') != std::string::npos) {
      fs::path p = fs::path(exe).is_absolute() ? fs::path(exe) : fs::path(launch_dir_) / exe;
      p = p.lexically_normal();
      if (!is_executable_file(p)) {
        throw ConfigError(file_, line_of(node), key, "'" + p.string() + "' is not an executable file");
      }
      return p.string();
    }
    std::vector<std::string> dirs;
    if (!bin_dir_.empty()) dirs.push_back(bin_dir_);
    const char* path_env = std::getenv("PATH");
    std::string path_text = path_env ? path_env : "/usr/local/bin:/usr/bin:/bin";
    size_t start = 0;
    while (true) {
      const size_t colon = path_text.find(':', start);
      const std::string dir = path_text.substr(start, colon == std::string::npos ? std::string::npos : colon - start);
      dirs.push_back(dir.empty() ? "." : dir);
      if (colon == std::string::npos) break;
      start = colon + 1;
    }
    for (const auto& dir : dirs) {
      fs::path p = fs::path(dir) / exe;
      if (is_executable_file(p)) return fs::absolute(p).lexically_normal().string();
    }
    throw ConfigError(file_, line_of(node), key,
                      "'" + exe + "' not found in " + (bin_dir_.empty() ? "" : bin_dir_ + " or ") + "PATH");
  }

  std::string resolve_config(const std::string& path, const YAML::Node& node, const std::string& key) {
    if (path.empty()) throw ConfigError(file_, line_of(node), key, "is empty");
    fs::path p = fs::path(path).is_absolute() ? fs::path(path) : fs::path(launch_dir_) / path;
    p = p.lexically_normal();
    std::error_code ec;
    if (!fs::is_regular_file(p, ec)) {
      throw ConfigError(file_, line_of(node), key, "config file '" + p.string() + "' does not exist");
    }
    return p.string();
  }

  std::string file_, launch_dir_, bin_dir_;
};

bool needs_quoting(const std::string& word) {
  if (word.empty()) return true;
  for (char c : word) {
    const bool safe = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                      std::string("_@%+=:,./-").find(c) != std::string::npos;
    if (!safe) return true;
  }
  return false;
}

std::string show_number(double v) {
  std::string s = std::to_string(v);
  s.erase(s.find_last_not_of('0') + 1);
  if (!s.empty() && s.back() == '.') s.pop_back();
  return s;
}

}  // namespace

const char* restart_policy_name(RestartPolicy policy) {
  return policy == RestartPolicy::OnFailure ? "on-failure" : "never";
}

std::vector<std::string> ProcessSpec::command() const {
  std::vector<std::string> words{executable};
  words.insert(words.end(), args.begin(), args.end());
  if (!config.empty()) {
    words.emplace_back("--config");
    words.push_back(config);
  }
  for (const auto& o : overrides) {
    words.emplace_back("--set");
    words.push_back(o);
  }
  return words;
}

const ProcessSpec* LaunchFile::find(const std::string& name) const {
  for (const auto& p : processes) {
    if (p.name == name) return &p;
  }
  return nullptr;
}

std::map<std::string, std::string> LaunchFile::environment_of(const ProcessSpec& process) const {
  std::map<std::string, std::string> env = environment;
  for (const auto& [k, v] : process.environment) env[k] = v;
  return env;
}

std::string self_exe_dir() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string() : exe.parent_path().string();
}

LaunchFile parse_launch_file(const std::string& text, const std::string& path, const LoadOptions& options) {
  const fs::path abs = fs::absolute(path).lexically_normal();
  const std::string bin_dir = options.bin_dir.empty() ? self_exe_dir() : options.bin_dir;
  Reader reader(abs.string(), abs.parent_path().string(), bin_dir);
  return reader.read(config::parse_yaml(text, abs.string()));
}

LaunchFile load_launch_file(const std::string& path, const LoadOptions& options) {
  const fs::path abs = fs::absolute(path).lexically_normal();
  const std::string bin_dir = options.bin_dir.empty() ? self_exe_dir() : options.bin_dir;
  Reader reader(abs.string(), abs.parent_path().string(), bin_dir);
  return reader.read(config::load_yaml_file(abs.string()));
}

void apply_override(LaunchFile& launch, const std::string& text) {
  const size_t dot = text.find('.');
  const size_t eq = text.find('=');
  if (dot == std::string::npos || dot == 0 || eq == std::string::npos || eq < dot + 2) {
    throw ConfigError("--set", 0, text, "must look like PROCESS.KEY=VALUE");
  }
  const std::string name = text.substr(0, dot);
  for (auto& p : launch.processes) {
    if (p.name == name) {
      p.overrides.push_back(text.substr(dot + 1));
      return;
    }
  }
  std::string names;
  for (const auto& p : launch.processes) names += (names.empty() ? "" : ", ") + p.name;
  throw ConfigError("--set", 0, text,
                    "no process named '" + name + "' in " + launch.path + "; processes: " + names);
}

void apply_domain_id(LaunchFile& launch, int domain) {
  if (domain < 0 || domain > 232) {
    throw std::invalid_argument("DDS domain id " + std::to_string(domain) + " is outside 0 .. 232");
  }
  for (auto& p : launch.processes) p.environment["MILEPOST_DOMAIN_ID"] = std::to_string(domain);
}

std::string shell_quote(const std::vector<std::string>& words) {
  std::string out;
  for (const auto& w : words) {
    if (!out.empty()) out += ' ';
    if (!needs_quoting(w)) {
      out += w;
      continue;
    }
    out += '\'';
    for (char c : w) {
      if (c == '\'') {
        out += "'\\''";
      } else {
        out += c;
      }
    }
    out += '\'';
  }
  return out;
}

std::string describe(const LaunchFile& launch) {
  std::string out = "launch file: " + launch.path + "\n";
  out += "stop_timeout_s: " + show_number(launch.stop_timeout_s) + "\n";
  for (const auto& p : launch.processes) {
    out += p.name + ":\n";
    out += "  command: " + shell_quote(p.command()) + "\n";
    std::string env;
    for (const auto& [k, v] : launch.environment_of(p)) env += " " + shell_quote({k + "=" + v});
    out += "  environment:" + (env.empty() ? std::string(" (inherited only)") : env) + "\n";
    out += "  restart: " + std::string(restart_policy_name(p.restart));
    if (p.restart == RestartPolicy::OnFailure) {
      out += " (max_restarts " + std::to_string(p.max_restarts) + ", restart_delay_s " +
             show_number(p.restart_delay_s) + ")";
    }
    out += "\n";
    out += std::string("  required: ") + (p.required ? "true" : "false") + "\n";
    if (p.start_delay_s > 0.0) out += "  start_delay_s: " + show_number(p.start_delay_s) + "\n";
  }
  return out;
}

}  // namespace milepost::launch
