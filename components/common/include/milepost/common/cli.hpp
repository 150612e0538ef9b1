#pragma once
// A small command-line parser shared by every milepost executable: --help generated from the
// declared options, a clear message and exit code 2 for a bad command line.
#include <functional>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace milepost::cli {

// Thrown for a bad command line; what() names the option and what it accepts.
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class ArgParser {
 public:
  ArgParser(std::string program, std::string summary);

  // --name (no value). Returns *this for chaining.
  ArgParser& flag(const std::string& name, const std::string& help);
  // --name VALUE (also --name=VALUE); repeatable options collect every value.
  ArgParser& option(const std::string& name, const std::string& metavar, const std::string& help,
                    std::optional<std::string> default_value = std::nullopt, bool repeatable = false);
  // Positional arguments, in order; the last may take the rest ("FILE...").
  ArgParser& positional(const std::string& name, const std::string& help, bool required = true,
                        bool rest = false);
  // Free text appended to --help (examples, environment variables).
  ArgParser& epilog(const std::string& text);

  // Parses argv[first..]. Returns false when --help was given (help already printed to stdout).
  // Throws UsageError otherwise.
  bool parse(int argc, char** argv, int first = 1);
  bool parse(const std::vector<std::string>& args);

  bool has(const std::string& name) const;
  std::string get(const std::string& name) const;  // value, default, or UsageError
  std::optional<std::string> get_optional(const std::string& name) const;
  std::vector<std::string> get_all(const std::string& name) const;
  double get_double(const std::string& name) const;
  long long get_int(const std::string& name) const;
  const std::vector<std::string>& positionals() const { return positional_values_; }

  std::string help() const;
  const std::string& program() const { return program_; }

 private:
  struct Spec {
    std::string name, metavar, help;
    std::optional<std::string> default_value;
    bool takes_value = false;
    bool repeatable = false;
  };
  struct Positional {
    std::string name, help;
    bool required = true;
    bool rest = false;
  };
  const Spec* find(const std::string& name) const;

  std::string program_, summary_, epilog_;
  std::vector<Spec> specs_;
  std::vector<Positional> positional_specs_;
  std::map<std::string, std::vector<std::string>> values_;
  std::vector<std::string> positional_values_;
};

// Parses a number with a clear error naming `what`.
double parse_double(const std::string& text, const std::string& what);
long long parse_int(const std::string& text, const std::string& what);
// "a,b,c" -> {"a","b","c"}
std::vector<std::string> split(const std::string& text, char sep);

// Runs `body`, turning UsageError into exit 2 (message + "see --help") and any other exception
// into exit 1, so every executable reports errors the same way.
int run_main(const std::string& program, const std::function<int()>& body);

}  // namespace milepost::cli
