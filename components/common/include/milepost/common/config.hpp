#pragma once
// YAML configuration loaded into config structs, with validation.
//
// A config struct declares its keys once, in a static describe():
//
//   struct TalkerConfig {
//     double rate_hz = 10.0;
//     std::string topic = "/sensors/imu";
//     static void describe(config::Schema<TalkerConfig>& s) {
//       s.field("rate_hz", &TalkerConfig::rate_hz, "publish rate, Hz").range(0.1, 1000.0);
//       s.field("topic", &TalkerConfig::topic, "topic name");
//     }
//   };
//   auto cfg = config::load<TalkerConfig>("talker.yaml", {"rate_hz=50"});
//
// The defaults are the struct's initializers. An unknown key, a value of the wrong type or out of
// range throws ConfigError naming the file, the line, the key and what is allowed; nodes turn it
// into exit code 2. Nested structs with their own describe() are sections (`s.section(...)`),
// addressed as "section.key" in overrides.
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <functional>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

namespace milepost::config {

class ConfigError : public std::runtime_error {
 public:
  ConfigError(std::string file, int line, std::string key, std::string problem);
  const std::string& file() const { return file_; }
  const std::string& key() const { return key_; }
  int line() const { return line_; }  // 1-based; 0 when not from a file line
  const std::string& problem() const { return problem_; }

 private:
  std::string file_, key_, problem_;
  int line_;
};

// Where a value came from, for error messages.
struct Source {
  std::string file;  // "<override>" for --set
  std::string prefix;  // "section." for nested keys
};

namespace detail {

template <typename V>
struct ValueTraits;

std::string type_error(const YAML::Node& node, const char* expected);
std::string scalar_text(const YAML::Node& node);

template <>
struct ValueTraits<bool> {
  static const char* name() { return "a boolean (true/false)"; }
  static bool parse(const YAML::Node& n, std::string& err) {
    bool v = false;
    if (!n.IsScalar() || !YAML::convert<bool>::decode(n, v)) err = type_error(n, name());
    return v;
  }
  static std::string show(bool v) { return v ? "true" : "false"; }
};

template <typename V>
struct NumberTraits {
  static const char* name() { return std::is_integral_v<V> ? "an integer" : "a number"; }
  static V parse(const YAML::Node& n, std::string& err) {
    V v{};
    if (!n.IsScalar() || !YAML::convert<V>::decode(n, v)) {
      err = type_error(n, name());
      return v;
    }
    if constexpr (std::is_floating_point_v<V>) {
      if (!std::isfinite(v)) err = "must be finite, got '" + scalar_text(n) + "'";
    } else {
      // yaml-cpp accepts "1.5" for an int by truncation on some versions: refuse it.
      const std::string text = scalar_text(n);
      if (text.find_first_of(".eE") != std::string::npos && text.find("0x") != 0) {
        err = type_error(n, name());
      }
    }
    return v;
  }
  static std::string show(V v) {
    std::ostringstream o;
    o << v;
    return o.str();
  }
};
template <> struct ValueTraits<int> : NumberTraits<int> {};
template <> struct ValueTraits<long> : NumberTraits<long> {};
template <> struct ValueTraits<long long> : NumberTraits<long long> {};
template <> struct ValueTraits<unsigned> : NumberTraits<unsigned> {};
template <> struct ValueTraits<unsigned long> : NumberTraits<unsigned long> {};
template <> struct ValueTraits<unsigned long long> : NumberTraits<unsigned long long> {};
template <> struct ValueTraits<float> : NumberTraits<float> {};
template <> struct ValueTraits<double> : NumberTraits<double> {};

template <>
struct ValueTraits<std::string> {
  static const char* name() { return "a string"; }
  static std::string parse(const YAML::Node& n, std::string& err) {
    if (!n.IsScalar()) {
      err = type_error(n, name());
      return {};
    }
    return n.Scalar();
  }
  static std::string show(const std::string& v) { return "\"" + v + "\""; }
};

template <typename E>
struct ValueTraits<std::vector<E>> {
  static std::string name() { return std::string("a list of ") + ValueTraits<E>::name(); }
  static std::vector<E> parse(const YAML::Node& n, std::string& err) {
    std::vector<E> out;
    if (!n.IsSequence()) {
      err = type_error(n, "a list");
      return out;
    }
    for (size_t i = 0; i < n.size(); ++i) {
      std::string e;
      out.push_back(ValueTraits<E>::parse(n[i], e));
      if (!e.empty()) {
        err = "element " + std::to_string(i) + ": " + e;
        return out;
      }
    }
    return out;
  }
  static std::string show(const std::vector<E>& v) {
    std::string s = "[";
    for (size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + ValueTraits<E>::show(v[i]);
    return s + "]";
  }
};

}  // namespace detail

// One key of a schema, type-erased.
template <typename T>
struct FieldEntry {
  std::string key;
  std::string help;
  std::string allowed;  // "0.1 .. 1000", "one of fused, ndt-only"; empty = any value of its type
  // Assigns from YAML; returns "" or the problem.
  std::function<std::string(T&, const YAML::Node&)> assign;
  std::function<std::string(const T&)> show;
  // For sections: the nested schema's apply (file, node, prefix); empty for plain fields.
  std::function<void(T&, const YAML::Node&, const Source&)> apply_section;
  std::function<void(const T&, std::vector<std::string>&, const std::string&)> describe_section;
  std::function<void(T&, const std::string& subkey, const std::string& value, const Source&)>
      override_section;
};

template <typename T>
class Schema {
 public:
  template <typename V>
  class FieldBuilder {
   public:
    FieldBuilder(Schema& s, size_t index, V T::*member) : schema_(s), index_(index), member_(member) {}
    // Inclusive numeric range.
    FieldBuilder& range(V lo, V hi) {
      static_assert(std::is_arithmetic_v<V>, "range() needs a number");
      auto& e = schema_.entries_[index_];
      e.allowed = detail::ValueTraits<V>::show(lo) + " .. " + detail::ValueTraits<V>::show(hi);
      add_check([lo, hi, allowed = e.allowed](const V& v) -> std::string {
        if (v < lo || v > hi) return "out of range, allowed " + allowed;
        return {};
      });
      return *this;
    }
    FieldBuilder& min(V lo) {
      auto& e = schema_.entries_[index_];
      e.allowed = ">= " + detail::ValueTraits<V>::show(lo);
      add_check([lo, allowed = e.allowed](const V& v) -> std::string {
        if (v < lo) return "out of range, allowed " + allowed;
        return {};
      });
      return *this;
    }
    FieldBuilder& one_of(std::vector<std::string> values) {
      static_assert(std::is_same_v<V, std::string>, "one_of() needs a string");
      auto& e = schema_.entries_[index_];
      std::string list;
      for (const auto& v : values) list += (list.empty() ? "" : ", ") + v;
      e.allowed = "one of " + list;
      add_check([values, allowed = e.allowed](const V& v) -> std::string {
        for (const auto& a : values) {
          if (a == v) return {};
        }
        return "'" + v + "' is not allowed, allowed " + allowed;
      });
      return *this;
    }
    // Any other rule: returns "" or the problem.
    FieldBuilder& check(std::function<std::string(const V&)> rule, std::string allowed) {
      schema_.entries_[index_].allowed = std::move(allowed);
      add_check(std::move(rule));
      return *this;
    }

   private:
    void add_check(std::function<std::string(const V&)> rule) {
      auto& e = schema_.entries_[index_];
      auto previous = e.assign;
      auto member = member_;
      e.assign = [previous, rule, member](T& obj, const YAML::Node& n) -> std::string {
        V saved = obj.*member;
        std::string err = previous(obj, n);
        if (err.empty()) err = rule(obj.*member);
        if (!err.empty()) obj.*member = saved;
        return err;
      };
    }
    Schema& schema_;
    size_t index_;
    V T::*member_;
  };

  template <typename V>
  FieldBuilder<V> field(const std::string& key, V T::*member, const std::string& help) {
    FieldEntry<T> e;
    e.key = key;
    e.help = help;
    e.assign = [member](T& obj, const YAML::Node& n) -> std::string {
      std::string err;
      V v = detail::ValueTraits<V>::parse(n, err);
      if (err.empty()) obj.*member = std::move(v);
      return err;
    };
    e.show = [member](const T& obj) { return detail::ValueTraits<V>::show(obj.*member); };
    entries_.push_back(std::move(e));
    return FieldBuilder<V>(*this, entries_.size() - 1, member);
  }

  // A nested struct with its own static describe(Schema<S>&).
  template <typename S>
  void section(const std::string& key, S T::*member, const std::string& help);

  // A list of nested structs (each with its own describe()), written as a YAML list of maps.
  template <typename S>
  void section_list(const std::string& key, std::vector<S> T::*member, const std::string& help);

  // A rule over the whole struct, checked after every key is read ("" or the problem).
  void rule(std::function<std::string(const T&)> r) { rules_.push_back(std::move(r)); }

  const std::vector<FieldEntry<T>>& entries() const { return entries_; }
  const std::vector<std::function<std::string(const T&)>>& rules() const { return rules_; }

  void apply(T& obj, const YAML::Node& map, const Source& src) const;
  void apply_override(T& obj, const std::string& key, const std::string& value,
                      const Source& src) const;
  // "key = value  # help (allowed)" lines, for --help and --print-config.
  void describe(const T& obj, std::vector<std::string>& lines, const std::string& prefix) const;

 private:
  const FieldEntry<T>* find(const std::string& key) const {
    for (const auto& e : entries_) {
      if (e.key == key) return &e;
    }
    return nullptr;
  }
  std::string known_keys(const std::string& prefix) const {
    std::string s;
    for (const auto& e : entries_) s += (s.empty() ? "" : ", ") + prefix + e.key;
    return s;
  }
  std::vector<FieldEntry<T>> entries_;
  std::vector<std::function<std::string(const T&)>> rules_;
};

template <typename T>
const Schema<T>& schema_of() {
  static const Schema<T> schema = [] {
    Schema<T> s;
    T::describe(s);
    return s;
  }();
  return schema;
}

template <typename T>
template <typename S>
void Schema<T>::section(const std::string& key, S T::*member, const std::string& help) {
  FieldEntry<T> e;
  e.key = key;
  e.help = help;
  e.allowed = "a section";
  e.apply_section = [member, key](T& obj, const YAML::Node& n, const Source& src) {
    if (!n.IsMap()) {
      throw ConfigError(src.file, n.Mark().line + 1, src.prefix + key,
                        detail::type_error(n, "a map of keys"));
    }
    schema_of<S>().apply(obj.*member, n, Source{src.file, src.prefix + key + "."});
  };
  e.describe_section = [member, key](const T& obj, std::vector<std::string>& lines,
                                     const std::string& prefix) {
    schema_of<S>().describe(obj.*member, lines, prefix + key + ".");
  };
  e.override_section = [member, key](T& obj, const std::string& subkey, const std::string& value,
                                     const Source& src) {
    schema_of<S>().apply_override(obj.*member, subkey, value, Source{src.file, src.prefix + key + "."});
  };
  entries_.push_back(std::move(e));
}

template <typename T>
template <typename S>
void Schema<T>::section_list(const std::string& key, std::vector<S> T::*member, const std::string& help) {
  FieldEntry<T> e;
  e.key = key;
  e.help = help;
  e.allowed = "a list of maps";
  e.apply_section = [member, key](T& obj, const YAML::Node& n, const Source& src) {
    if (!n.IsSequence()) {
      throw ConfigError(src.file, n.Mark().line + 1, src.prefix + key, detail::type_error(n, "a list of maps"));
    }
    std::vector<S> items;
    for (size_t i = 0; i < n.size(); ++i) {
      const std::string where = src.prefix + key + "[" + std::to_string(i) + "]";
      if (!n[i].IsMap()) {
        throw ConfigError(src.file, n[i].Mark().line + 1, where, detail::type_error(n[i], "a map of keys"));
      }
      S item{};
      schema_of<S>().apply(item, n[i], Source{src.file, where + "."});
      items.push_back(std::move(item));
    }
    obj.*member = std::move(items);
  };
  e.describe_section = [member, key](const T& obj, std::vector<std::string>& lines, const std::string& prefix) {
    const auto& items = obj.*member;
    lines.push_back(prefix + key + " = [" + std::to_string(items.size()) + " entries]");
    for (size_t i = 0; i < items.size(); ++i) {
      schema_of<S>().describe(items[i], lines, prefix + key + "[" + std::to_string(i) + "].");
    }
  };
  e.override_section = [key](T&, const std::string&, const std::string&, const Source& src) {
    throw ConfigError(src.file, 0, src.prefix + key, "is a list of sections; set it in the file");
  };
  entries_.push_back(std::move(e));
}

template <typename T>
void Schema<T>::apply(T& obj, const YAML::Node& map, const Source& src) const {
  for (auto it = map.begin(); it != map.end(); ++it) {
    const std::string key = it->first.IsScalar() ? it->first.Scalar() : std::string("?");
    const int line = it->first.Mark().line + 1;
    const FieldEntry<T>* e = find(key);
    if (e == nullptr) {
      throw ConfigError(src.file, line, src.prefix + key,
                        "unknown key; known keys: " + known_keys(src.prefix));
    }
    if (e->apply_section) {
      e->apply_section(obj, it->second, src);
      continue;
    }
    std::string err = e->assign(obj, it->second);
    if (!err.empty()) throw ConfigError(src.file, it->second.Mark().line + 1, src.prefix + key, err);
  }
  for (const auto& r : rules_) {
    std::string err = r(obj);
    if (!err.empty()) throw ConfigError(src.file, 0, src.prefix.empty() ? "(config)" : src.prefix, err);
  }
}

template <typename T>
void Schema<T>::apply_override(T& obj, const std::string& key, const std::string& value,
                               const Source& src) const {
  const auto dot = key.find('.');
  const std::string head = key.substr(0, dot);
  const FieldEntry<T>* e = find(head);
  if (e == nullptr) {
    throw ConfigError(src.file, 0, src.prefix + head, "unknown key; known keys: " + known_keys(src.prefix));
  }
  if (e->override_section) {
    if (dot == std::string::npos) {
      throw ConfigError(src.file, 0, src.prefix + head, "is a section; set one of its keys");
    }
    e->override_section(obj, key.substr(dot + 1), value, src);
    return;
  }
  if (dot != std::string::npos) {
    throw ConfigError(src.file, 0, src.prefix + key, "'" + head + "' is not a section");
  }
  YAML::Node node;
  try {
    node = YAML::Load(value);
  } catch (const YAML::Exception&) {
    node = YAML::Node(value);
  }
  if (node.IsNull()) node = YAML::Node(value);
  std::string err = e->assign(obj, node);
  if (!err.empty()) throw ConfigError(src.file, 0, src.prefix + key, err);
}

template <typename T>
void Schema<T>::describe(const T& obj, std::vector<std::string>& lines,
                         const std::string& prefix) const {
  for (const auto& e : entries_) {
    if (e.describe_section) {
      e.describe_section(obj, lines, prefix);
      continue;
    }
    std::string line = prefix + e.key + " = " + e.show(obj);
    std::string note = e.help;
    if (!e.allowed.empty()) note += (note.empty() ? "" : "; ") + std::string("allowed ") + e.allowed;
    if (!note.empty()) line += "    # " + note;
    lines.push_back(line);
  }
}

// Parses YAML text with a clear ConfigError on a syntax error.
YAML::Node parse_yaml(const std::string& text, const std::string& file);
YAML::Node load_yaml_file(const std::string& path);

// Loads `path` ("" = defaults only) into T, then applies "key=value" overrides.
template <typename T>
T load(const std::string& path, const std::vector<std::string>& overrides = {}) {
  T cfg{};
  const Schema<T>& schema = schema_of<T>();
  if (!path.empty()) {
    YAML::Node root = load_yaml_file(path);
    if (!root.IsNull()) {
      if (!root.IsMap()) {
        throw ConfigError(path, root.Mark().line + 1, "(top level)", "must be a map of keys");
      }
      schema.apply(cfg, root, Source{path, ""});
    }
  }
  for (const auto& o : overrides) {
    const auto eq = o.find('=');
    if (eq == std::string::npos || eq == 0) {
      throw ConfigError("<override>", 0, o, "an override must look like key=value");
    }
    schema.apply_override(cfg, o.substr(0, eq), o.substr(eq + 1), Source{"<override>", ""});
  }
  if (!overrides.empty()) {
    for (const auto& r : schema.rules()) {
      std::string err = r(cfg);
      if (!err.empty()) throw ConfigError(path.empty() ? "<override>" : path, 0, "(config)", err);
    }
  }
  return cfg;
}

template <typename T>
std::vector<std::string> describe(const T& cfg) {
  std::vector<std::string> lines;
  schema_of<T>().describe(cfg, lines, "");
  return lines;
}

}  // namespace milepost::config
