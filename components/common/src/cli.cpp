#include "milepost/common/cli.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <sstream>

#include "milepost/common/config.hpp"

namespace milepost::cli {

ArgParser::ArgParser(std::string program, std::string summary)
    : program_(std::move(program)), summary_(std::move(summary)) {
  flag("help", "show this help and exit");
}

ArgParser& ArgParser::flag(const std::string& name, const std::string& help) {
  specs_.push_back({name, "", help, std::nullopt, false, false});
  return *this;
}

ArgParser& ArgParser::option(const std::string& name, const std::string& metavar,
                             const std::string& help, std::optional<std::string> default_value,
                             bool repeatable) {
  specs_.push_back({name, metavar, help, std::move(default_value), true, repeatable});
  return *this;
}

ArgParser& ArgParser::positional(const std::string& name, const std::string& help, bool required,
                                 bool rest) {
  positional_specs_.push_back({name, help, required, rest});
  return *this;
}

ArgParser& ArgParser::epilog(const std::string& text) {
  epilog_ = text;
  return *this;
}

const ArgParser::Spec* ArgParser::find(const std::string& name) const {
  for (const auto& s : specs_) {
    if (s.name == name) return &s;
  }
  return nullptr;
}

bool ArgParser::parse(int argc, char** argv, int first) {
  std::vector<std::string> args;
  for (int i = first; i < argc; ++i) args.emplace_back(argv[i]);
  return parse(args);
}

bool ArgParser::parse(const std::vector<std::string>& args) {
  values_.clear();
  positional_values_.clear();
  bool only_positionals = false;
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string& arg = args[i];
    if (!only_positionals && arg == "--") {
      only_positionals = true;
      continue;
    }
    if (!only_positionals && arg.size() > 2 && arg.compare(0, 2, "--") == 0) {
      std::string name = arg.substr(2);
      std::optional<std::string> inline_value;
      if (auto eq = name.find('='); eq != std::string::npos) {
        inline_value = name.substr(eq + 1);
        name = name.substr(0, eq);
      }
      const Spec* spec = find(name);
      if (spec == nullptr) throw UsageError("unknown option --" + name);
      if (name == "help") {
        std::cout << help();
        return false;
      }
      if (!spec->takes_value) {
        if (inline_value) throw UsageError("option --" + name + " takes no value");
        values_[name].push_back("true");
        continue;
      }
      std::string value;
      if (inline_value) {
        value = *inline_value;
      } else {
        if (i + 1 >= args.size()) throw UsageError("option --" + name + " needs a value " + spec->metavar);
        value = args[++i];
      }
      auto& slot = values_[name];
      if (!spec->repeatable && !slot.empty()) throw UsageError("option --" + name + " given twice");
      slot.push_back(value);
      continue;
    }
    if (arg == "-h") {
      std::cout << help();
      return false;
    }
    positional_values_.push_back(arg);
  }
  size_t required = 0;
  bool has_rest = false;
  for (const auto& p : positional_specs_) {
    if (p.required) ++required;
    has_rest = has_rest || p.rest;
  }
  if (positional_values_.size() < required) {
    throw UsageError("missing argument " + positional_specs_[positional_values_.size()].name);
  }
  if (!has_rest && positional_values_.size() > positional_specs_.size()) {
    throw UsageError("unexpected argument '" + positional_values_[positional_specs_.size()] + "'");
  }
  return true;
}

bool ArgParser::has(const std::string& name) const {
  auto it = values_.find(name);
  return it != values_.end() && !it->second.empty();
}

std::optional<std::string> ArgParser::get_optional(const std::string& name) const {
  auto it = values_.find(name);
  if (it != values_.end() && !it->second.empty()) return it->second.back();
  const Spec* spec = find(name);
  if (spec != nullptr && spec->default_value) return spec->default_value;
  return std::nullopt;
}

std::string ArgParser::get(const std::string& name) const {
  auto value = get_optional(name);
  if (!value) throw UsageError("option --" + name + " is required");
  return *value;
}

std::vector<std::string> ArgParser::get_all(const std::string& name) const {
  auto it = values_.find(name);
  if (it == values_.end()) return {};
  return it->second;
}

double ArgParser::get_double(const std::string& name) const {
  return parse_double(get(name), "--" + name);
}

long long ArgParser::get_int(const std::string& name) const { return parse_int(get(name), "--" + name); }

std::string ArgParser::help() const {
  std::ostringstream out;
  out << "usage: " << program_;
  if (specs_.size() > 1) out << " [options]";
  for (const auto& p : positional_specs_) {
    std::string n = p.name + (p.rest ? "..." : "");
    out << ' ' << (p.required ? n : "[" + n + "]");
  }
  out << "\n\n" << summary_ << "\n";
  if (!positional_specs_.empty()) {
    out << "\narguments:\n";
    for (const auto& p : positional_specs_) {
      std::string n = "  " + p.name;
      out << n << std::string(n.size() < 28 ? 28 - n.size() : 1, ' ') << p.help << "\n";
    }
  }
  out << "\noptions:\n";
  for (const auto& s : specs_) {
    std::string n = "  --" + s.name + (s.takes_value ? " " + s.metavar : "");
    out << n << std::string(n.size() < 28 ? 28 - n.size() : 1, ' ') << s.help;
    if (s.default_value) out << " (default: " << *s.default_value << ")";
    out << "\n";
  }
  if (!epilog_.empty()) out << "\n" << epilog_ << (epilog_.back() == '\n' ? "" : "\n");
  return out.str();
}

double parse_double(const std::string& text, const std::string& what) {
  errno = 0;
  char* end = nullptr;
  double v = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size() || errno == ERANGE || !std::isfinite(v)) {
    throw UsageError(what + ": '" + text + "' is not a finite number");
  }
  return v;
}

long long parse_int(const std::string& text, const std::string& what) {
  errno = 0;
  char* end = nullptr;
  long long v = std::strtoll(text.c_str(), &end, 10);
  if (text.empty() || end != text.c_str() + text.size() || errno == ERANGE) {
    throw UsageError(what + ": '" + text + "' is not an integer");
  }
  return v;
}

std::vector<std::string> split(const std::string& text, char sep) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : text) {
    if (c == sep) {
      out.push_back(cur);
      cur.clear();
    } else {
      cur.push_back(c);
    }
  }
  out.push_back(cur);
  return out;
}

int run_main(const std::string& program, const std::function<int()>& body) {
  try {
    return body();
  } catch (const UsageError& e) {
    std::cerr << program << ": " << e.what() << " (see " << program << " --help)\n";
    return 2;
  } catch (const config::ConfigError& e) {
    std::cerr << program << ": " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << program << ": error: " << e.what() << "\n";
    return 1;
  }
}

}  // namespace milepost::cli
