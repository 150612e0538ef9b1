#pragma once
// Runs the processes of a launch file and supervises them until the graph ends.
//
//   Supervisor sup(launch, [](const std::string& line) { std::cout << line << '\n'; });
//   std::thread stopper([&] { ...; sup.request_stop(); });
//   int rc = sup.run();
//
// Each child runs in its own process group (so a terminal's Ctrl-C reaches only the launcher,
// which then stops the children itself) with its stdout and stderr on pipes. Every line either
// stream writes reaches the output sink as "[name] line", in the order the launcher reads them; a
// last line without a newline is passed on when the stream closes.
//
// The graph ends when
//   - a required process has exited for good (after its restarts): run() returns 0 if it exited
//     with 0, else 1;
//   - request_stop() is called: run() returns 0, unless a required process had already ended it;
//   - without required processes, every process has exited for good: run() returns 1 if any of
//     them failed (non-zero exit or killed by a signal the launcher did not send), else 0.
// Stopping sends SIGTERM to every child's process group, last in the launch file first, waits
// up to stop_timeout_s, SIGKILLs the groups still alive and reaps every child. A second
// request_stop() while stopping SIGKILLs at once. Exits caused by the launcher's own signals are
// never failures and never restart.
#include <atomic>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "milepost/launch/launch_file.hpp"

namespace milepost::launch {

using OutputSink = std::function<void(const std::string& line)>;

// How one process ended, for the caller's summary.
struct ProcessOutcome {
  std::string name;
  int starts = 0;                 // 1 + restarts; 0 when it never started
  bool exited = false;            // its last run ended with an exit code ...
  int exit_code = 0;
  int signal = 0;                 // ... or was killed by this signal
  bool stopped_by_launcher = false;  // its last run ended because the graph was stopped
  bool failed = false;            // counted as a failure (see above)
};

class Supervisor {
 public:
  // `output` gets every prefixed line; empty = write them to stdout.
  explicit Supervisor(LaunchFile launch, OutputSink output = {});
  ~Supervisor();
  Supervisor(const Supervisor&) = delete;
  Supervisor& operator=(const Supervisor&) = delete;

  // Starts the graph and returns when it has ended and every child has been reaped. Once only.
  int run();

  // Safe from any thread and from a signal handler; before run() it makes run() start nothing.
  void request_stop() noexcept;

  // Valid after run(): one entry per process, in launch-file order.
  const std::vector<ProcessOutcome>& outcomes() const;

 private:
  struct Graph;
  std::unique_ptr<Graph> graph_;
  int wake_read_ = -1;
  int wake_write_ = -1;
  std::atomic<int> stop_requests_{0};
};

// Writes `line` and a newline to stdout in one write, so lines from a launcher and anything
// else sharing the terminal do not interleave mid-line.
void write_line_to_stdout(const std::string& line);

}  // namespace milepost::launch
