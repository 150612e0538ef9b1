#include "milepost/launch/supervisor.hpp"

#include <fcntl.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <signal.h>
#include <sys/syscall.h>
#include <sys/wait.h>

#include <chrono>
#include <condition_variable>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "milepost/launch/launch_file.hpp"
#include "scratch_dir.hpp"

namespace milepost::launch {
namespace {
namespace fs = std::filesystem;
using ::testing::Contains;
using ::testing::HasSubstr;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// Every line the supervisor passes on, observable from another thread while it runs.
class LineLog {
 public:
  OutputSink sink() {
    return [this](const std::string& line) {
      std::lock_guard<std::mutex> lock(mutex_);
      lines_.push_back(line);
      cv_.notify_all();
    };
  }
  bool wait_for(const std::string& line, double timeout_s = 5.0) {
    std::unique_lock<std::mutex> lock(mutex_);
    return cv_.wait_for(lock, std::chrono::duration<double>(timeout_s), [&] {
      for (const auto& l : lines_) {
        if (l == line) return true;
      }
      return false;
    });
  }
  std::vector<std::string> lines() {
    std::lock_guard<std::mutex> lock(mutex_);
    return lines_;
  }

 private:
  std::mutex mutex_;
  std::condition_variable cv_;
  std::vector<std::string> lines_;
};

// Processes of group `pgid` that are still alive (zombies waiting for init to reap them are dead).
int live_members(pid_t pgid) {
  int n = 0;
  for (const auto& entry : fs::directory_iterator("/proc")) {
    std::ifstream in(entry.path() / "stat");
    std::string stat;
    if (!std::getline(in, stat)) continue;
    const size_t paren = stat.rfind(')');
    if (paren == std::string::npos) continue;
    std::istringstream fields(stat.substr(paren + 1));
    char state = 0;
    pid_t ppid = 0, pgrp = 0;
    fields >> state >> ppid >> pgrp;
    if (pgrp == pgid && state != 'Z' && state != 'X') ++n;
  }
  return n;
}

// True when every process of group `pgid` has died; a process that has closed its pipes may take
// a moment more to finish exiting.
bool group_gone(pid_t pgid) {
  if (pgid <= 0) return false;
  const auto deadline = Clock::now() + std::chrono::seconds(1);
  while (live_members(pgid) > 0) {
    if (Clock::now() > deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return true;
}

class SupervisorTest : public ::testing::Test {
 protected:

  std::string path(const std::string& rel) const { return (dir_ / rel).string(); }
  std::string write_launch(const std::string& text, const std::string& name = "graph.yaml") {
    std::ofstream(path(name)) << text;
    return path(name);
  }
  LaunchFile load(const std::string& text) { return load_launch_file(write_launch(text)); }
  int count_lines(const std::string& rel) const {
    std::ifstream in(path(rel));
    int n = 0;
    for (std::string line; std::getline(in, line);) ++n;
    return n;
  }
  pid_t read_pid(const std::string& rel) const {
    std::ifstream in(path(rel));
    pid_t pid = -1;
    in >> pid;
    return pid;
  }

  ::milepost::test::ScratchDir scratch_{"milepost_supervisor"};
  const fs::path dir_ = scratch_.path();
};

TEST_F(SupervisorTest, OutputLinesArePrefixedWithTheProcessName) {
  LineLog log;
  Supervisor sup(load(R"(processes:
  - name: talker
    executable: /bin/sh
    args: [-c, "echo hello; echo oops >&2; printf 'no newline'"]
  - name: other_one
    executable: /bin/sh
    args: [-c, "echo 'two words'"]
)"),
                 log.sink());
  EXPECT_EQ(sup.run(), 0);
  const auto lines = log.lines();
  EXPECT_THAT(lines, Contains("[talker] hello"));
  EXPECT_THAT(lines, Contains("[talker] oops"));
  EXPECT_THAT(lines, Contains("[talker] no newline"));
  EXPECT_THAT(lines, Contains("[other_one] two words"));
  EXPECT_EQ(lines.size(), 4u);
}

TEST_F(SupervisorTest, RequiredProcessExitStopsTheGraphWithZero) {
  Supervisor sup(load(R"(stop_timeout_s: 5
processes:
  - name: main
    executable: /bin/sh
    args: [-c, "sleep 0.2"]
    required: true
  - name: sibling
    executable: /bin/sh
    args: [-c, "echo $$ > ${LAUNCH_DIR}/sibling.pid; sleep 30; true"]
)"),
                 [](const std::string&) {});
  const auto t0 = Clock::now();
  EXPECT_EQ(sup.run(), 0);
  EXPECT_LT(seconds_since(t0), 3.0);
  const auto& o = sup.outcomes();
  ASSERT_EQ(o.size(), 2u);
  EXPECT_TRUE(o[0].exited);
  EXPECT_EQ(o[0].exit_code, 0);
  EXPECT_FALSE(o[0].failed);
  EXPECT_TRUE(o[1].stopped_by_launcher);
  EXPECT_FALSE(o[1].failed);
}

TEST_F(SupervisorTest, RequiredProcessFailureEndsTheGraphWithNonZero) {
  Supervisor sup(load(R"(processes:
  - name: main
    executable: /bin/sh
    args: [-c, "sleep 0.1; exit 3"]
    required: true
  - name: sibling
    executable: /bin/sh
    args: [-c, "sleep 30; true"]
)"),
                 [](const std::string&) {});
  const auto t0 = Clock::now();
  EXPECT_EQ(sup.run(), 1);
  EXPECT_LT(seconds_since(t0), 3.0);
  EXPECT_EQ(sup.outcomes()[0].exit_code, 3);
  EXPECT_TRUE(sup.outcomes()[0].failed);
  EXPECT_TRUE(sup.outcomes()[1].stopped_by_launcher);
}

TEST_F(SupervisorTest, OnFailureRestartsExactlyMaxRestartsTimes) {
  Supervisor sup(load(R"(processes:
  - name: flaky
    executable: /bin/sh
    args: [-c, "echo run >> ${LAUNCH_DIR}/runs; exit 1"]
    restart: on-failure
    max_restarts: 3
    restart_delay_s: 0.05
)"),
                 [](const std::string&) {});
  EXPECT_EQ(sup.run(), 1);
  EXPECT_EQ(count_lines("runs"), 4);  // the first run and three restarts
  EXPECT_EQ(sup.outcomes()[0].starts, 4);
  EXPECT_TRUE(sup.outcomes()[0].failed);
}

TEST_F(SupervisorTest, ProcessKilledBySignalCountsAsFailureAndIsRestarted) {
  Supervisor sup(load(R"(processes:
  - name: crashy
    executable: /bin/sh
    args: [-c, "echo run >> ${LAUNCH_DIR}/runs; kill -KILL $$"]
    restart: on-failure
    max_restarts: 1
    restart_delay_s: 0
)"),
                 [](const std::string&) {});
  EXPECT_EQ(sup.run(), 1);
  EXPECT_EQ(count_lines("runs"), 2);
  EXPECT_FALSE(sup.outcomes()[0].exited);
  EXPECT_EQ(sup.outcomes()[0].signal, SIGKILL);
}

TEST_F(SupervisorTest, ProcessExitingZeroIsNeverRestarted) {
  Supervisor sup(load(R"(processes:
  - name: once
    executable: /bin/sh
    args: [-c, "echo run >> ${LAUNCH_DIR}/runs; exit 0"]
    restart: on-failure
    max_restarts: 3
    restart_delay_s: 0
)"),
                 [](const std::string&) {});
  EXPECT_EQ(sup.run(), 0);
  EXPECT_EQ(count_lines("runs"), 1);
  EXPECT_EQ(sup.outcomes()[0].starts, 1);
}

TEST_F(SupervisorTest, NeverPolicyLeavesAFailedProcessDown) {
  Supervisor sup(load(R"(processes:
  - name: fails
    executable: /bin/sh
    args: [-c, "echo run >> ${LAUNCH_DIR}/runs; exit 1"]
  - name: fine
    executable: /bin/sh
    args: [-c, "exit 0"]
)"),
                 [](const std::string&) {});
  EXPECT_EQ(sup.run(), 1);
  EXPECT_EQ(count_lines("runs"), 1);
  EXPECT_TRUE(sup.outcomes()[0].failed);
  EXPECT_FALSE(sup.outcomes()[1].failed);
}

TEST_F(SupervisorTest, RequiredOnFailureProcessEndsTheGraphOnlyAfterItsRestarts) {
  Supervisor sup(load(R"(processes:
  - name: main
    executable: /bin/sh
    args: [-c, "echo run >> ${LAUNCH_DIR}/runs; exit 2"]
    restart: on-failure
    max_restarts: 2
    restart_delay_s: 0.05
    required: true
  - name: sibling
    executable: /bin/sh
    args: [-c, "sleep 30; true"]
)"),
                 [](const std::string&) {});
  EXPECT_EQ(sup.run(), 1);
  EXPECT_EQ(count_lines("runs"), 3);
  EXPECT_TRUE(sup.outcomes()[1].stopped_by_launcher);
}

TEST_F(SupervisorTest, RequestStopFromAnotherThreadTerminatesEveryChild) {
  LineLog log;
  Supervisor sup(load(R"(processes:
  - name: a
    executable: /bin/sh
    args: [-c, "echo $$ > ${LAUNCH_DIR}/a.pid; echo ready; sleep 30; true"]
  - name: b
    executable: /bin/sh
    args: [-c, "echo $$ > ${LAUNCH_DIR}/b.pid; echo ready; sleep 30; true"]
    restart: on-failure
)"),
                 log.sink());
  std::thread stopper([&] {
    EXPECT_TRUE(log.wait_for("[a] ready"));
    EXPECT_TRUE(log.wait_for("[b] ready"));
    sup.request_stop();
  });
  const auto t0 = Clock::now();
  const int rc = sup.run();
  stopper.join();
  EXPECT_EQ(rc, 0);
  EXPECT_LT(seconds_since(t0), 4.0);
  for (const auto& o : sup.outcomes()) {
    EXPECT_EQ(o.starts, 1) << o.name;  // a stop is not a failure: no restart
    EXPECT_TRUE(o.stopped_by_launcher) << o.name;
    EXPECT_FALSE(o.failed) << o.name;
  }
  // The shells and their `sleep` children are gone: the whole group was signalled.
  EXPECT_TRUE(group_gone(read_pid("a.pid")));
  EXPECT_TRUE(group_gone(read_pid("b.pid")));
}

TEST_F(SupervisorTest, ChildIgnoringSigtermIsKilledAfterTheStopTimeout) {
  LineLog log;
  Supervisor sup(load(R"(stop_timeout_s: 0.5
processes:
  - name: stubborn
    executable: /bin/sh
    args: [-c, "trap '' TERM; echo $$ > ${LAUNCH_DIR}/s.pid; echo ready; sleep 30; true"]
)"),
                 log.sink());
  Clock::time_point stop_sent;
  std::thread stopper([&] {
    EXPECT_TRUE(log.wait_for("[stubborn] ready"));
    stop_sent = Clock::now();
    sup.request_stop();
  });
  const int rc = sup.run();
  const double stop_s = seconds_since(stop_sent);
  stopper.join();
  EXPECT_EQ(rc, 0);
  EXPECT_GE(stop_s, 0.45);
  EXPECT_LT(stop_s, 3.0);
  EXPECT_FALSE(sup.outcomes()[0].exited);
  EXPECT_EQ(sup.outcomes()[0].signal, SIGKILL);
  EXPECT_FALSE(sup.outcomes()[0].failed);
  EXPECT_TRUE(group_gone(read_pid("s.pid")));
}

TEST_F(SupervisorTest, SecondStopRequestKillsWithoutWaitingForTheTimeout) {
  LineLog log;
  Supervisor sup(load(R"(stop_timeout_s: 20
processes:
  - name: stubborn
    executable: /bin/sh
    args: [-c, "trap '' TERM; echo ready; sleep 30; true"]
)"),
                 log.sink());
  std::thread stopper([&] {
    EXPECT_TRUE(log.wait_for("[stubborn] ready"));
    sup.request_stop();
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    sup.request_stop();
  });
  const auto t0 = Clock::now();
  EXPECT_EQ(sup.run(), 0);
  stopper.join();
  EXPECT_LT(seconds_since(t0), 4.0);
  EXPECT_EQ(sup.outcomes()[0].signal, SIGKILL);
}

TEST_F(SupervisorTest, ExecFailureIsReportedOnTheProcessOutputAndCountsAsFailure) {
  const std::string bogus = path("bogus");
  std::ofstream(bogus) << "\x7f not a program\n";
  fs::permissions(bogus, fs::perms::owner_all);
  LineLog log;
  Supervisor sup(load("processes:\n  - {name: bogus, executable: ./bogus}\n"), log.sink());
  EXPECT_EQ(sup.run(), 1);
  ASSERT_EQ(log.lines().size(), 1u);
  EXPECT_THAT(log.lines()[0], HasSubstr("[bogus] milepost-launch: cannot execute " + bogus + ": errno "));
  EXPECT_EQ(sup.outcomes()[0].exit_code, 127);
  EXPECT_TRUE(sup.outcomes()[0].failed);
}

TEST_F(SupervisorTest, ChildStdinIsDevNull) {
  LineLog log;
  Supervisor sup(load(R"(processes:
  - name: reader
    executable: /bin/sh
    args: [-c, "if read line; then echo \"got $line\"; else echo eof; fi"]
)"),
                 log.sink());
  EXPECT_EQ(sup.run(), 0);
  EXPECT_THAT(log.lines(), ::testing::ElementsAre("[reader] eof"));
}

TEST_F(SupervisorTest, StopRequestedBeforeRunStartsNothing) {
  Supervisor sup(load(R"(processes:
  - name: a
    executable: /bin/sh
    args: [-c, "touch ${LAUNCH_DIR}/started"]
)"),
                 [](const std::string&) {});
  sup.request_stop();
  EXPECT_EQ(sup.run(), 0);
  EXPECT_FALSE(fs::exists(path("started")));
  EXPECT_EQ(sup.outcomes()[0].starts, 0);
}

TEST_F(SupervisorTest, StartDelayDefersTheStart) {
  LineLog log;
  Supervisor sup(load(R"(processes:
  - name: late
    executable: /bin/sh
    args: [-c, "echo late"]
    start_delay_s: 0.3
  - name: early
    executable: /bin/sh
    args: [-c, "echo early"]
)"),
                 log.sink());
  const auto t0 = Clock::now();
  EXPECT_EQ(sup.run(), 0);
  EXPECT_GE(seconds_since(t0), 0.3);
  EXPECT_THAT(log.lines(), ::testing::ElementsAre("[early] early", "[late] late"));
}

TEST_F(SupervisorTest, LeftoverBackgroundChildDoesNotKeepTheGraphAlive) {
  LineLog log;
  Supervisor sup(load(R"(processes:
  - name: forks
    executable: /bin/sh
    args: [-c, "sleep 30 & echo started"]
)"),
                 log.sink());
  const auto t0 = Clock::now();
  EXPECT_EQ(sup.run(), 0);
  EXPECT_LT(seconds_since(t0), 3.0);
  EXPECT_THAT(log.lines(), Contains("[forks] started"));
}

TEST_F(SupervisorTest, EnvironmentReachesTheChild) {
  LineLog log;
  LaunchFile lf = load(R"(environment: {FOO: file, SHARED: file}
processes:
  - name: a
    executable: /bin/sh
    args: [-c, "echo \"$FOO $SHARED $BAR $MILEPOST_DOMAIN_ID\""]
    environment: {SHARED: process, BAR: "${LAUNCH_DIR}"}
)");
  apply_domain_id(lf, 42);
  Supervisor sup(std::move(lf), log.sink());
  EXPECT_EQ(sup.run(), 0);
  EXPECT_THAT(log.lines(), ::testing::ElementsAre("[a] file process " + dir_.string() + " 42"));
}

// --- the milepost-launch executable ---

struct Launcher {
  pid_t pid = -1;
  int out = -1;          // the launcher's stdout
  std::string captured;  // what has been read from it
  std::string err_file;  // the launcher's stderr

  // Reads stdout until `text` has appeared or the timeout passed.
  bool read_until(const std::string& text, double timeout_s = 5.0) {
    const auto deadline = Clock::now() + std::chrono::duration<double>(timeout_s);
    while (captured.find(text) == std::string::npos) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()).count();
      if (left <= 0) return false;
      pollfd p{out, POLLIN, 0};
      if (::poll(&p, 1, static_cast<int>(left)) <= 0) continue;
      char buf[4096];
      const ssize_t n = ::read(out, buf, sizeof buf);
      if (n <= 0) return captured.find(text) != std::string::npos;
      captured.append(buf, static_cast<size_t>(n));
    }
    return true;
  }
  // Exit code, or -1 when it did not exit in time (it is then killed).
  int wait(double timeout_s = 8.0) {
    read_until("\x01 never printed", timeout_s);  // drain stdout until it closes or time runs out
    const int pidfd = static_cast<int>(::syscall(SYS_pidfd_open, pid, 0));
    pollfd p{pidfd, POLLIN, 0};
    const bool exited = ::poll(&p, 1, static_cast<int>(timeout_s * 1000)) == 1;
    ::close(pidfd);
    if (!exited) ::kill(pid, SIGKILL);
    int status = 0;
    ::waitpid(pid, &status, 0);
    ::close(out);
    if (!exited) return -1;
    return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  }
  std::string err() const {
    std::ifstream in(err_file);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }
};

class LauncherTest : public SupervisorTest {
 protected:
  Launcher spawn(std::vector<std::string> args) {
    const std::string exe = std::string(MILEPOST_BIN_DIR) + "/milepost-launch";
    args.insert(args.begin(), exe);
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    Launcher l;
    l.err_file = path("launcher.err");
    int fds[2];
    EXPECT_EQ(::pipe2(fds, O_CLOEXEC), 0);
    const int err = ::open(l.err_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    l.pid = ::fork();
    if (l.pid == 0) {
      ::dup2(fds[1], STDOUT_FILENO);
      ::dup2(err, STDERR_FILENO);
      ::execv(argv[0], argv.data());
      ::_exit(127);
    }
    ::close(fds[1]);
    ::close(err);
    l.out = fds[0];
    return l;
  }
};

TEST_F(LauncherTest, SigtermStopsTheChildrenAndExitsZero) {
  const std::string file = write_launch(R"(processes:
  - name: a
    executable: /bin/sh
    args: [-c, "echo $$ > ${LAUNCH_DIR}/a.pid; echo ready; sleep 30; true"]
  - name: b
    executable: /bin/sh
    args: [-c, "sleep 30; true"]
    required: true
)");
  Launcher l = spawn({file});
  ASSERT_TRUE(l.read_until("[a] ready\n")) << l.captured << l.err();
  const auto t0 = Clock::now();
  ASSERT_EQ(::kill(l.pid, SIGTERM), 0);
  EXPECT_EQ(l.wait(), 0) << l.err();
  EXPECT_LT(seconds_since(t0), 4.0);
  EXPECT_TRUE(group_gone(read_pid("a.pid")));
}

TEST_F(LauncherTest, ListPrintsEachProcessAndStartsNothing) {
  const std::string file = write_launch(R"(processes:
  - name: toucher
    executable: /bin/sh
    args: [-c, "touch ${LAUNCH_DIR}/started"]
    restart: on-failure
)");
  Launcher l = spawn({file, "--list", "--domain", "5", "--set", "toucher.rate_hz=9"});
  EXPECT_EQ(l.wait(), 0) << l.err();
  EXPECT_THAT(l.captured, HasSubstr("toucher:\n  command: /bin/sh -c 'touch " + dir_.string() +
                                        "/started' --set rate_hz=9\n"));
  EXPECT_THAT(l.captured, HasSubstr("environment: MILEPOST_DOMAIN_ID=5"));
  EXPECT_THAT(l.captured, HasSubstr("restart: on-failure"));
  EXPECT_FALSE(fs::exists(path("started")));
}

TEST_F(LauncherTest, DomainEnvironmentAndSetReachTheChild) {
  const std::string file = write_launch(R"(environment: {FOO: bar}
processes:
  - name: a
    executable: /bin/sh
    args: [-c, "echo \"domain=$MILEPOST_DOMAIN_ID foo=$FOO args=$*\"; echo to-stderr >&2", sh]
)");
  Launcher l = spawn({file, "--domain", "7", "--set", "a.rate_hz=50"});
  EXPECT_EQ(l.wait(), 0) << l.err();
  EXPECT_THAT(l.captured, HasSubstr("[a] domain=7 foo=bar args=--set rate_hz=50\n"));
  EXPECT_THAT(l.captured, HasSubstr("[a] to-stderr\n"));
}

TEST_F(LauncherTest, BadLaunchFileExitsTwoNamingFileAndLine) {
  const std::string file = write_launch(R"(processes:
  - name: a
    executable: /bin/sh
    restart: sometimes
)");
  Launcher l = spawn({file});
  EXPECT_EQ(l.wait(), 2);
  EXPECT_THAT(l.err(), HasSubstr(file + ":4"));
  EXPECT_THAT(l.err(), HasSubstr("restart"));
}

TEST_F(LauncherTest, BadCommandLineExitsTwo) {
  const std::string file = write_launch("processes:\n  - {name: a, executable: /bin/sh, args: [-c, 'touch started']}\n");
  EXPECT_EQ(spawn({file, "--set", "nobody.x=1"}).wait(), 2);
  EXPECT_EQ(spawn({file, "--domain", "233"}).wait(), 2);
  EXPECT_EQ(spawn({file, "--stop-timeout", "soon"}).wait(), 2);
  EXPECT_EQ(spawn({}).wait(), 2);
  EXPECT_FALSE(fs::exists(path("started")));
}

TEST_F(LauncherTest, HelpDocumentsTheFormat) {
  Launcher l = spawn({"--help"});
  EXPECT_EQ(l.wait(), 0);
  EXPECT_THAT(l.captured, HasSubstr("usage: milepost-launch"));
  EXPECT_THAT(l.captured, HasSubstr("on-failure"));
  EXPECT_THAT(l.captured, HasSubstr("${LAUNCH_DIR}"));
}

}  // namespace
}  // namespace milepost::launch
