#pragma once
// Leveled logging to stderr: "[LEVEL] [component] message". The launcher prefixes the process name.
#include <sstream>
#include <string>

namespace milepost::log {

enum class Level { Debug = 0, Info = 1, Warn = 2, Error = 3, Off = 4 };

void set_level(Level level);
Level level();
// "debug", "info", "warn", "error", "off"; false for anything else.
bool parse_level(const std::string& text, Level& out);
const char* level_name(Level level);
void set_component(const std::string& name);
void write(Level level, const std::string& message);

class Line {
 public:
  explicit Line(Level level) : level_(level) {}
  Line(const Line&) = delete;
  Line& operator=(const Line&) = delete;
  ~Line() { write(level_, stream_.str()); }
  template <typename T>
  Line& operator<<(const T& value) {
    stream_ << value;
    return *this;
  }

 private:
  Level level_;
  std::ostringstream stream_;
};

}  // namespace milepost::log

// Usable as a statement anywhere, including an unbraced if: the switch swallows the else.
#define MILEPOST_LOG(lvl)                                   \
  switch (0)                                                \
  default:                                                  \
    if (::milepost::log::level() > (lvl)) {                 \
    } else                                                  \
      ::milepost::log::Line(lvl)
#define LOG_DEBUG MILEPOST_LOG(::milepost::log::Level::Debug)
#define LOG_INFO MILEPOST_LOG(::milepost::log::Level::Info)
#define LOG_WARN MILEPOST_LOG(::milepost::log::Level::Warn)
#define LOG_ERROR MILEPOST_LOG(::milepost::log::Level::Error)
