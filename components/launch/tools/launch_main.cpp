// milepost-launch: starts the processes of a launch file and supervises them.
#include <signal.h>

#include <cstdlib>
#include <iostream>

#include "milepost/common/cli.hpp"
#include "milepost/common/log.hpp"
#include "milepost/launch/launch_file.hpp"
#include "milepost/launch/supervisor.hpp"

namespace {

milepost::launch::Supervisor* g_supervisor = nullptr;

void on_stop_signal(int) {
  if (g_supervisor != nullptr) g_supervisor->request_stop();
}

const char* kFormat = R"(launch file (YAML):
  stop_timeout_s: 5                  # SIGTERM -> SIGKILL grace when stopping (default 5)
  environment: {NAME: value}         # for every process
  processes:                         # started in this order
    - name: talker                   # unique, [A-Za-z0-9_-]+
      executable: milepost-demo-node # bare name: this program's directory, then PATH;
                                     # with a '/': relative to the launch file's directory
      args: [--role, talker]         # ${LAUNCH_DIR}, ${BIN_DIR} are expanded
      config: ../config/talker.yaml  # passed as --config ABS_PATH (relative to the launch file)
      set: {rate_hz: 50}             # passed as --set rate_hz=50
      environment: {NAME: value}
      restart: never                 # never | on-failure (non-zero exit or killed by a signal)
      max_restarts: 3                # with on-failure (default 3)
      restart_delay_s: 0.5
      required: false                # its exit stops every other process and the launcher
      start_delay_s: 0

output: each line a child writes, on stdout or stderr, is printed on stdout as "[name] line";
the launcher's own messages go to stderr. Children run in their own process groups with stdin
from /dev/null; SIGINT/SIGTERM/SIGHUP to the launcher stop them (SIGTERM to each group, last
in the file first, then SIGKILL after stop_timeout_s; a second signal SIGKILLs at once).

exit status: 0 when the graph was stopped by a signal, when a required process exited with 0,
or (without required processes) when every process exited with 0; 1 when a required process
failed or, without required processes, when any process failed for good; 2 for a bad command
line or launch file (the message names the file and line).

environment: MILEPOST_LOG_LEVEL (debug|info|warn|error|off) sets the launcher's own log level.)";

int launch_main(int argc, char** argv) {
  namespace cli = milepost::cli;
  namespace launch = milepost::launch;
  cli::ArgParser args("milepost-launch",
                      "Starts the processes of a launch file, prefixes their output with their name, "
                      "restarts them by policy and stops them together.");
  args.positional("LAUNCH_FILE", "the launch file (YAML)")
      .option("set", "PROC.KEY=VALUE", "append `--set KEY=VALUE` to process PROC (repeatable)",
              std::nullopt, true)
      .flag("list", "print each process's command line, environment and policy; start nothing")
      .option("domain", "N", "set MILEPOST_DOMAIN_ID=N (0..232) for every process")
      .option("stop-timeout", "S", "SIGTERM -> SIGKILL grace in seconds, instead of the file's")
      .epilog(kFormat);
  if (!args.parse(argc, argv)) return 0;

  if (const char* level = std::getenv("MILEPOST_LOG_LEVEL")) {
    milepost::log::Level parsed;
    if (milepost::log::parse_level(level, parsed)) milepost::log::set_level(parsed);
  }
  milepost::log::set_component("launch");

  launch::LaunchFile file = launch::load_launch_file(args.positionals().at(0));
  for (const auto& o : args.get_all("set")) launch::apply_override(file, o);
  if (args.has("domain")) {
    const long long domain = args.get_int("domain");
    if (domain < 0 || domain > 232) {
      throw cli::UsageError("--domain: " + std::to_string(domain) + " is outside 0 .. 232");
    }
    launch::apply_domain_id(file, static_cast<int>(domain));
  }
  if (args.has("stop-timeout")) {
    const double timeout = args.get_double("stop-timeout");
    if (timeout < 0.0) throw cli::UsageError("--stop-timeout: must be >= 0");
    file.stop_timeout_s = timeout;
  }
  if (args.has("list")) {
    std::cout << launch::describe(file) << std::flush;
    return 0;
  }

  launch::Supervisor supervisor(std::move(file));
  g_supervisor = &supervisor;
  struct sigaction stop {};
  stop.sa_handler = on_stop_signal;
  sigemptyset(&stop.sa_mask);
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) sigaction(sig, &stop, nullptr);
  // A closed stdout (`| head`) must not kill the launcher and orphan the children.
  signal(SIGPIPE, SIG_IGN);
  const int rc = supervisor.run();
  struct sigaction dfl {};
  dfl.sa_handler = SIG_DFL;
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) sigaction(sig, &dfl, nullptr);
  g_supervisor = nullptr;
  return rc;
}

}  // namespace

int main(int argc, char** argv) {
  return milepost::cli::run_main("milepost-launch", [&] { return launch_main(argc, argv); });
}
