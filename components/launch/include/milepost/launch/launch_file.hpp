#pragma once
// A launch file: the processes of a graph, how each is started, and what happens when one exits.
// The format is described in launch_configs/README.md. Every problem in a file is a
// config::ConfigError that names the file and the line.
#include <map>
#include <string>
#include <vector>

namespace milepost::launch {

enum class RestartPolicy { Never, OnFailure };

const char* restart_policy_name(RestartPolicy policy);

struct ProcessSpec {
  std::string name;        // unique within the file, [A-Za-z0-9_-]+
  std::string executable;  // absolute path, resolved at load time
  std::vector<std::string> args;  // ${LAUNCH_DIR} and ${BIN_DIR} already expanded
  std::string config;      // absolute path passed as `--config`, empty = none
  std::vector<std::string> overrides;  // "key=value", each passed as `--set key=value`, in order
  std::map<std::string, std::string> environment;  // on top of the launch file's environment
  RestartPolicy restart = RestartPolicy::Never;
  int max_restarts = 3;          // with RestartPolicy::OnFailure
  double restart_delay_s = 0.5;  // between an exit and the restart
  bool required = false;         // its exit stops the whole graph
  double start_delay_s = 0.0;    // after the launcher starts
  int line = 0;                  // where the entry starts in the launch file (1-based)

  // The full command line: executable, args, --config PATH, then one --set per override.
  std::vector<std::string> command() const;
};

struct LaunchFile {
  std::string path;  // absolute
  std::string dir;   // absolute directory of `path`, ${LAUNCH_DIR}
  double stop_timeout_s = 5.0;  // SIGTERM -> SIGKILL grace when the graph is stopped
  std::map<std::string, std::string> environment;  // for every process
  std::vector<ProcessSpec> processes;  // in file order, which is the start order

  const ProcessSpec* find(const std::string& name) const;
  // The variables a child gets on top of the launcher's own: the file's environment overlaid
  // with the process's.
  std::map<std::string, std::string> environment_of(const ProcessSpec& process) const;
};

struct LoadOptions {
  // ${BIN_DIR}, and the first place a bare executable name is looked up (then PATH).
  // Empty = the directory of the running executable (/proc/self/exe).
  std::string bin_dir;
};

// The directory holding the running executable.
std::string self_exe_dir();

LaunchFile load_launch_file(const std::string& path, const LoadOptions& options = {});
// Parses `text` as if it were the file at `path` (the path sets ${LAUNCH_DIR} and the messages).
LaunchFile parse_launch_file(const std::string& text, const std::string& path,
                             const LoadOptions& options = {});

// "proc.key=value": appends `--set key=value` to that process. ConfigError for a malformed
// override or an unknown process.
void apply_override(LaunchFile& launch, const std::string& override_text);
// MILEPOST_DOMAIN_ID=domain for every process, above any value from the file. 0 .. 232.
void apply_domain_id(LaunchFile& launch, int domain);

// What `--list` prints: each process with its command line, added environment and policy.
std::string describe(const LaunchFile& launch);
// A command line a shell reads back as the same words.
std::string shell_quote(const std::vector<std::string>& words);

}  // namespace milepost::launch
