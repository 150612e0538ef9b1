#include "milepost/common/log.hpp"

#include <atomic>
#include <cstdio>
#include <mutex>

namespace milepost::log {
namespace {
std::atomic<Level> g_level{Level::Info};
std::mutex g_mutex;
std::string g_component;
}  // namespace

void set_level(Level level) { g_level = level; }
Level level() { return g_level; }

bool parse_level(const std::string& text, Level& out) {
  static const std::pair<const char*, Level> names[] = {{"debug", Level::Debug},
                                                        {"info", Level::Info},
                                                        {"warn", Level::Warn},
                                                        {"error", Level::Error},
                                                        {"off", Level::Off}};
  for (const auto& [name, value] : names) {
    if (text == name) {
      out = value;
      return true;
    }
  }
  return false;
}

const char* level_name(Level level) {
  switch (level) {
    case Level::Debug: return "DEBUG";
    case Level::Info: return "INFO";
    case Level::Warn: return "WARN";
    case Level::Error: return "ERROR";
    case Level::Off: return "OFF";
  }
  return "?";
}

void set_component(const std::string& name) {
  std::lock_guard<std::mutex> lock(g_mutex);
  g_component = name;
}

void write(Level level, const std::string& message) {
  std::lock_guard<std::mutex> lock(g_mutex);
  if (g_component.empty()) {
    std::fprintf(stderr, "[%s] %s\n", level_name(level), message.c_str());
  } else {
    std::fprintf(stderr, "[%s] [%s] %s\n", level_name(level), g_component.c_str(), message.c_str());
  }
  std::fflush(stderr);
}

}  // namespace milepost::log
