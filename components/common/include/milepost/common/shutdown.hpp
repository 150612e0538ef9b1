#pragma once
// Clean stop on SIGINT/SIGTERM. The signals are blocked in every thread (call install() before
// any DDS participant exists, so its threads inherit the mask) and received by one watcher
// thread with sigwait, which runs the registered stop callbacks in normal thread context. The
// node then leaves spin() and destroys its participant, which removes its shared-memory files.
// A second signal while stopping ends the process at once (exit code 130).
#include <functional>

namespace milepost::shutdown {

// Idempotent. Installs the mask and starts the watcher thread.
void install();
// Called once, on the watcher thread, at the first SIGINT/SIGTERM (or request()).
int on_stop(std::function<void()> callback);
void remove(int id);
// Programmatic stop (tests, a required process finishing): same path as a signal.
void request();
bool requested();
// The signal that caused the stop (0 for request()).
int signal_number();

}  // namespace milepost::shutdown
