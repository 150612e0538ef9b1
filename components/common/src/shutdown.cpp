#include "milepost/common/shutdown.hpp"

#include <pthread.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <map>
#include <mutex>
#include <thread>

namespace milepost::shutdown {
namespace {
std::mutex g_mutex;
std::map<int, std::function<void()>> g_callbacks;
int g_next_id = 1;
std::atomic<bool> g_requested{false};
std::atomic<int> g_signal{0};
std::once_flag g_once;

void fire() {
  std::map<int, std::function<void()>> callbacks;
  {
    std::lock_guard<std::mutex> lock(g_mutex);
    callbacks = g_callbacks;
  }
  for (auto& [id, cb] : callbacks) cb();
}

void watch(sigset_t set) {
  for (;;) {
    int sig = 0;
    if (sigwait(&set, &sig) != 0) continue;
    if (g_requested.exchange(true)) {
      // Second signal: the user insists.
      _exit(130);
    }
    g_signal = sig;
    fire();
  }
}
}  // namespace

void install() {
  std::call_once(g_once, [] {
    sigset_t set;
    sigemptyset(&set);
    sigaddset(&set, SIGINT);
    sigaddset(&set, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &set, nullptr);
    std::thread(watch, set).detach();
  });
}

int on_stop(std::function<void()> callback) {
  int id = 0;
  {
    std::lock_guard<std::mutex> lock(g_mutex);
    id = g_next_id++;
    g_callbacks[id] = callback;
  }
  // Registered after the stop: honour it at once (callbacks are idempotent stops).
  if (g_requested) callback();
  return id;
}

void remove(int id) {
  std::lock_guard<std::mutex> lock(g_mutex);
  g_callbacks.erase(id);
}

void request() {
  if (g_requested.exchange(true)) return;
  fire();
}

bool requested() { return g_requested; }
int signal_number() { return g_signal; }

}  // namespace milepost::shutdown
