#include "milepost/launch/supervisor.hpp"

#include <fcntl.h>
#include <poll.h>
#include <pthread.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <map>
#include <stdexcept>
#include <system_error>

#include "milepost/common/log.hpp"

extern char** environ;

namespace milepost::launch {
namespace {

using Clock = std::chrono::steady_clock;

// A line longer than this is passed on in pieces rather than buffered without bound.
constexpr size_t kMaxLine = 64 * 1024;
// After SIGKILL, how long to wait for pipes held open by processes that left their group.
constexpr auto kPipeGrace = std::chrono::seconds(1);
// Without pidfds (kernels before 5.3) exits are noticed by polling waitpid at this period.
constexpr auto kReapPeriod = std::chrono::milliseconds(50);

enum class Phase { Waiting, Running, Done };

struct Child {
  const ProcessSpec* spec = nullptr;
  std::vector<std::string> argv_words, env_words;
  std::vector<char*> argv, envp;
  std::string exec_error_prefix;  // written by the forked child if execve fails
  Phase phase = Phase::Waiting;
  Clock::time_point start_at;
  pid_t pid = -1;
  int pidfd = -1;
  int restarts = 0;
  bool signalled = false;  // the current run was sent SIGTERM/SIGKILL by the launcher
  ProcessOutcome outcome;
};

// One end of a child's stdout or stderr pipe; it may outlive the child's run.
struct Stream {
  int fd = -1;
  size_t child = 0;
  pid_t pgid = -1;
  std::string pending;
};

std::string describe_status(const ProcessOutcome& o) {
  if (o.exited) return "exited with code " + std::to_string(o.exit_code);
  return std::string("was killed by signal ") + std::to_string(o.signal) + " (" + ::strsignal(o.signal) + ")";
}

void close_fd(int& fd) {
  if (fd >= 0) ::close(fd);
  fd = -1;
}

// pidfd_open(2) through syscall(): glibc 2.36's <sys/pidfd.h> lacks C linkage for C++.
int open_pidfd(pid_t pid) {
#ifdef SYS_pidfd_open
  return static_cast<int>(::syscall(SYS_pidfd_open, pid, 0));
#else
  (void)pid;
  errno = ENOSYS;
  return -1;
#endif
}

int poll_timeout_ms(Clock::time_point now, Clock::time_point until) {
  if (until <= now) return 0;
  const auto ms = std::chrono::ceil<std::chrono::milliseconds>(until - now).count();
  return ms > 60000 ? 60000 : static_cast<int>(ms);
}

}  // namespace

struct Supervisor::Graph {
  LaunchFile launch;
  OutputSink output;
  std::vector<Child> children;
  std::vector<Stream> streams;
  std::vector<ProcessOutcome> outcomes;
  bool ran = false;
  bool stopping = false;
  bool killed = false;
  Clock::time_point kill_at, killed_at;
  int result = -1;  // decided by a required process or a stop request; -1 = not yet

  void prepare() {
    std::map<std::string, std::string> inherited;
    for (char** e = environ; e != nullptr && *e != nullptr; ++e) {
      const std::string entry(*e);
      const size_t eq = entry.find('=');
      if (eq != std::string::npos) inherited[entry.substr(0, eq)] = entry.substr(eq + 1);
    }
    children.resize(launch.processes.size());
    for (size_t i = 0; i < children.size(); ++i) {
      Child& c = children[i];
      c.spec = &launch.processes[i];
      c.outcome.name = c.spec->name;
      c.argv_words = c.spec->command();
      std::map<std::string, std::string> env = inherited;
      for (const auto& [k, v] : launch.environment_of(*c.spec)) env[k] = v;
      for (const auto& [k, v] : env) c.env_words.push_back(k + "=" + v);
      for (auto& w : c.argv_words) c.argv.push_back(w.data());
      c.argv.push_back(nullptr);
      for (auto& w : c.env_words) c.envp.push_back(w.data());
      c.envp.push_back(nullptr);
      c.exec_error_prefix = "milepost-launch: cannot execute " + c.spec->executable + ": errno ";
    }
  }

  void emit(size_t child, const std::string& text) {
    output("[" + children[child].spec->name + "] " + text);
  }

  // Reads what is available; false when the stream has closed.
  bool read_stream(Stream& s) {
    char buf[16384];
    const ssize_t n = ::read(s.fd, buf, sizeof buf);
    if (n < 0 && (errno == EAGAIN || errno == EINTR)) return true;
    if (n <= 0) {
      if (!s.pending.empty()) emit(s.child, s.pending);
      s.pending.clear();
      close_fd(s.fd);
      return false;
    }
    s.pending.append(buf, static_cast<size_t>(n));
    size_t begin = 0;
    for (size_t nl = s.pending.find('\n'); nl != std::string::npos; nl = s.pending.find('\n', begin)) {
      emit(s.child, s.pending.substr(begin, nl - begin));
      begin = nl + 1;
    }
    s.pending.erase(0, begin);
    if (s.pending.size() >= kMaxLine) {
      emit(s.child, s.pending);
      s.pending.clear();
    }
    return true;
  }

  void start(size_t index, Clock::time_point now) {
    Child& c = children[index];
    int out[2] = {-1, -1}, err[2] = {-1, -1};
    const int devnull = ::open("/dev/null", O_RDONLY | O_CLOEXEC);
    if (devnull < 0 || ::pipe2(out, O_CLOEXEC) != 0 || ::pipe2(err, O_CLOEXEC) != 0) {
      const int e = errno;
      for (int* fd : {&out[0], &out[1], &err[0], &err[1]}) close_fd(*fd);
      if (devnull >= 0) ::close(devnull);
      start_failed(index, std::string("cannot create pipes: ") + std::strerror(e), now);
      return;
    }
    const pid_t parent = ::getpid();
    // Signals stay blocked across the fork until the child has its default dispositions: a stop
    // signal that arrives in between then kills the child instead of running the launcher's
    // handler in it (and the child surviving to exec).
    sigset_t all, previous;
    sigfillset(&all);
    ::pthread_sigmask(SIG_SETMASK, &all, &previous);
    const pid_t pid = ::fork();
    if (pid == 0) {
      // Only async-signal-safe calls from here to execve: the launcher may have other threads.
      ::setpgid(0, 0);
      struct sigaction dfl {};
      dfl.sa_handler = SIG_DFL;
      for (int sig : {SIGPIPE, SIGINT, SIGTERM, SIGHUP, SIGQUIT, SIGCHLD}) ::sigaction(sig, &dfl, nullptr);
      sigset_t none;
      sigemptyset(&none);
      ::sigprocmask(SIG_SETMASK, &none, nullptr);
      // A launcher killed with SIGKILL cannot stop its children; the kernel does it instead.
      ::prctl(PR_SET_PDEATHSIG, SIGTERM);
      if (::getppid() != parent) ::_exit(126);
      ::dup2(devnull, STDIN_FILENO);
      ::dup2(out[1], STDOUT_FILENO);
      ::dup2(err[1], STDERR_FILENO);
      ::execve(c.argv[0], c.argv.data(), c.envp.data());
      const int e = errno;
      char digits[16];
      int n = 0;
      for (int v = e; n == 0 || v > 0; v /= 10) digits[n++] = static_cast<char>('0' + v % 10);
      ssize_t ignored = ::write(STDERR_FILENO, c.exec_error_prefix.data(), c.exec_error_prefix.size());
      while (n > 0) ignored = ::write(STDERR_FILENO, &digits[--n], 1);
      ignored = ::write(STDERR_FILENO, "\n", 1);
      (void)ignored;
      ::_exit(127);
    }
    const int fork_errno = errno;
    // Both sides set the group, so a stop sent to it right after the fork finds it.
    if (pid > 0) ::setpgid(pid, pid);
    ::pthread_sigmask(SIG_SETMASK, &previous, nullptr);
    ::close(devnull);
    close_fd(out[1]);
    close_fd(err[1]);
    if (pid < 0) {
      close_fd(out[0]);
      close_fd(err[0]);
      start_failed(index, std::string("cannot fork: ") + std::strerror(fork_errno), now);
      return;
    }
    ::setpgid(pid, pid);  // also done by the child; whichever runs first, the group exists now
    for (int fd : {out[0], err[0]}) {
      ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) | O_NONBLOCK);
      streams.push_back(Stream{fd, index, pid, {}});
    }
    c.pid = pid;
    c.pidfd = open_pidfd(pid);
    c.phase = Phase::Running;
    c.signalled = false;
    ++c.outcome.starts;
    LOG_INFO << "started " << c.spec->name << " (pid " << pid << "): " << shell_quote(c.argv_words);
  }

  void start_failed(size_t index, const std::string& why, Clock::time_point now) {
    LOG_ERROR << "cannot start " << children[index].spec->name << ": " << why;
    ++children[index].outcome.starts;
    ended(index, /*exited=*/true, 127, 0, now);
  }

  void reap(size_t index, Clock::time_point now) {
    Child& c = children[index];
    int status = 0;
    const pid_t r = ::waitpid(c.pid, &status, WNOHANG);
    if (r == 0 || (r < 0 && errno == EINTR)) return;
    close_fd(c.pidfd);
    c.pid = -1;
    if (r < 0) {
      LOG_ERROR << "lost track of " << c.spec->name << ": " << std::strerror(errno);
      ended(index, true, 127, 0, now);
      return;
    }
    if (WIFEXITED(status)) {
      ended(index, true, WEXITSTATUS(status), 0, now);
    } else if (WIFSIGNALED(status)) {
      ended(index, false, 0, WTERMSIG(status), now);
    }
  }

  void ended(size_t index, bool exited, int code, int sig, Clock::time_point now) {
    Child& c = children[index];
    ProcessOutcome& o = c.outcome;
    o.exited = exited;
    o.exit_code = exited ? code : 0;
    o.signal = exited ? 0 : sig;
    o.stopped_by_launcher = stopping || c.signalled;
    o.failed = !o.stopped_by_launcher && !(exited && code == 0);
    c.phase = Phase::Done;
    const std::string& name = c.spec->name;
    if (o.stopped_by_launcher) {
      LOG_INFO << name << " stopped (" << describe_status(o) << ")";
      return;
    }
    if (o.failed && c.spec->restart == RestartPolicy::OnFailure) {
      if (c.restarts < c.spec->max_restarts) {
        ++c.restarts;
        c.phase = Phase::Waiting;
        c.start_at = now + std::chrono::duration_cast<Clock::duration>(
                               std::chrono::duration<double>(c.spec->restart_delay_s));
        LOG_WARN << name << " " << describe_status(o) << "; restart " << c.restarts << " of "
                 << c.spec->max_restarts << " in " << c.spec->restart_delay_s << " s";
        return;
      }
      LOG_ERROR << name << " " << describe_status(o) << "; stays down after " << c.restarts << " restart"
                << (c.restarts == 1 ? "" : "s");
    } else if (o.failed) {
      LOG_ERROR << name << " " << describe_status(o);
    } else {
      LOG_INFO << name << " " << describe_status(o);
    }
    if (c.spec->required && !stopping) {
      result = o.failed ? 1 : 0;
      LOG_INFO << "required process " << name << " has ended; stopping the graph";
      begin_stop(now);
    }
  }

  // SIGTERM/SIGKILL to every group that may still have members, last in the launch file first.
  void signal_all(int sig) {
    for (size_t i = children.size(); i-- > 0;) {
      Child& c = children[i];
      if (c.phase == Phase::Running) {
        c.signalled = true;
        if (::kill(-c.pid, sig) != 0) ::kill(c.pid, sig);
      }
      for (const Stream& s : streams) {
        if (s.child == i && s.pgid != c.pid) ::kill(-s.pgid, sig);
      }
    }
  }

  void begin_stop(Clock::time_point now) {
    if (stopping) return;
    stopping = true;
    for (Child& c : children) {
      if (c.phase == Phase::Waiting) c.phase = Phase::Done;
    }
    kill_at = now + std::chrono::duration_cast<Clock::duration>(
                        std::chrono::duration<double>(launch.stop_timeout_s));
    signal_all(SIGTERM);
  }

  void kill_all(Clock::time_point now) {
    killed = true;
    killed_at = now;
    for (const Child& c : children) {
      if (c.phase == Phase::Running) {
        LOG_WARN << c.spec->name << " is still running; sending SIGKILL";
      }
    }
    signal_all(SIGKILL);
  }

  bool any(Phase phase) const {
    for (const Child& c : children) {
      if (c.phase == phase) return true;
    }
    return false;
  }
};

Supervisor::Supervisor(LaunchFile launch, OutputSink output) : graph_(std::make_unique<Graph>()) {
  graph_->launch = std::move(launch);
  graph_->output = output ? std::move(output) : OutputSink(write_line_to_stdout);
  graph_->prepare();
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC | O_NONBLOCK) != 0) {
    throw std::system_error(errno, std::generic_category(), "cannot create the launcher's wake-up pipe");
  }
  wake_read_ = fds[0];
  wake_write_ = fds[1];
}

Supervisor::~Supervisor() {
  // Only reached with live children if run() threw; never leave them behind.
  for (Child& c : graph_->children) {
    if (c.pid > 0) {
      ::kill(-c.pid, SIGKILL);
      ::kill(c.pid, SIGKILL);
      ::waitpid(c.pid, nullptr, 0);
    }
    close_fd(c.pidfd);
  }
  for (Stream& s : graph_->streams) close_fd(s.fd);
  close_fd(wake_read_);
  close_fd(wake_write_);
}

void Supervisor::request_stop() noexcept {
  const int saved = errno;
  stop_requests_.fetch_add(1);
  const char byte = 's';
  ssize_t ignored = ::write(wake_write_, &byte, 1);
  (void)ignored;
  errno = saved;
}

const std::vector<ProcessOutcome>& Supervisor::outcomes() const { return graph_->outcomes; }

int Supervisor::run() {
  Graph& g = *graph_;
  if (g.ran) throw std::logic_error("Supervisor::run() may be called once");
  g.ran = true;
  Clock::time_point now = Clock::now();
  for (Child& c : g.children) {
    c.start_at = now + std::chrono::duration_cast<Clock::duration>(
                           std::chrono::duration<double>(c.spec->start_delay_s));
  }
  int handled_requests = 0;
  std::vector<pollfd> fds;
  std::vector<size_t> fd_child;  // for pidfd entries: the child index

  while (true) {
    now = Clock::now();
    const int requests = stop_requests_.load();
    if (requests > handled_requests) {
      if (!g.stopping) {
        LOG_INFO << "stop requested; stopping the graph";
        if (g.result < 0) g.result = 0;
        g.begin_stop(now);
      } else if (!g.killed) {
        g.kill_all(now);
      }
      handled_requests = requests;
    }
    if (!g.stopping) {
      for (size_t i = 0; i < g.children.size(); ++i) {
        if (g.children[i].phase == Phase::Waiting && g.children[i].start_at <= now) g.start(i, now);
      }
      if (!g.any(Phase::Waiting) && !g.any(Phase::Running)) {
        bool failed = false;
        for (const Child& c : g.children) failed = failed || c.outcome.failed;
        if (g.result < 0) g.result = failed ? 1 : 0;
        g.begin_stop(now);  // nothing is running; this only ends output still held open
      }
    }
    if (g.stopping && !g.killed && now >= g.kill_at && (g.any(Phase::Running) || !g.streams.empty())) {
      g.kill_all(now);
    }
    if (g.stopping && !g.any(Phase::Running) &&
        (g.streams.empty() || (g.killed && now >= g.killed_at + kPipeGrace))) {
      break;
    }

    Clock::time_point wake = now + std::chrono::seconds(60);
    bool polling_reap = false;
    if (!g.stopping) {
      for (const Child& c : g.children) {
        if (c.phase == Phase::Waiting && c.start_at < wake) wake = c.start_at;
      }
    } else if (!g.killed) {
      wake = std::min(wake, g.kill_at);
    } else {
      wake = std::min(wake, g.killed_at + kPipeGrace);
    }
    fds.clear();
    fd_child.clear();
    fds.push_back({wake_read_, POLLIN, 0});
    for (size_t i = 0; i < g.children.size(); ++i) {
      const Child& c = g.children[i];
      if (c.phase != Phase::Running) continue;
      if (c.pidfd >= 0) {
        fds.push_back({c.pidfd, POLLIN, 0});
        fd_child.push_back(i);
      } else {
        polling_reap = true;
      }
    }
    const size_t first_stream = fds.size();
    for (const Stream& s : g.streams) fds.push_back({s.fd, POLLIN, 0});
    if (polling_reap) wake = std::min(wake, now + kReapPeriod);

    const int n = ::poll(fds.data(), fds.size(), poll_timeout_ms(now, wake));
    if (n < 0 && errno != EINTR) throw std::system_error(errno, std::generic_category(), "poll");
    now = Clock::now();
    if (n > 0 && (fds[0].revents & POLLIN)) {
      char buf[64];
      while (::read(wake_read_, buf, sizeof buf) > 0) {
      }
    }
    // Output before exits, so a process's last lines come before the launcher reacts to its end.
    if (n > 0) {
      std::vector<Stream> open;
      open.reserve(g.streams.size());
      for (size_t k = 0; k < g.streams.size(); ++k) {
        Stream& s = g.streams[k];
        if ((fds[first_stream + k].revents & (POLLIN | POLLHUP | POLLERR)) && !g.read_stream(s)) continue;
        open.push_back(std::move(s));
      }
      g.streams = std::move(open);
      for (size_t k = 1; k < first_stream; ++k) {
        if (fds[k].revents != 0) g.reap(fd_child[k - 1], now);
      }
    }
    if (polling_reap) {
      for (size_t i = 0; i < g.children.size(); ++i) {
        if (g.children[i].phase == Phase::Running && g.children[i].pidfd < 0) g.reap(i, now);
      }
    }
  }

  for (Stream& s : g.streams) {
    if (!s.pending.empty()) g.emit(s.child, s.pending);
    close_fd(s.fd);
  }
  g.streams.clear();
  g.outcomes.clear();
  for (const Child& c : g.children) g.outcomes.push_back(c.outcome);
  return g.result < 0 ? 0 : g.result;
}

void write_line_to_stdout(const std::string& line) {
  std::string text = line;
  text.push_back('\n');
  size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(STDOUT_FILENO, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return;  // stdout closed: the children keep running, their output is dropped
    done += static_cast<size_t>(n);
  }
}

}  // namespace milepost::launch
