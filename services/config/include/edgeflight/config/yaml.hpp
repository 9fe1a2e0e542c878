#pragma once
// YAML for configuration structs declared with visit() (param.hpp): loading a file over the
// defaults, and printing the configuration in force in a form that loading accepts back.
//
// Loading is type-checked (an integer key does not take 1.5, a list must have its length),
// names of choices are checked, and every key of the file that no visit() declared is an error
// naming its full path. Messages carry the file ("cfg.yaml: node.camera.width_px: ...").
// Values are range-checked afterwards by config::validate() (once command-line overrides are in).
#include <yaml-cpp/yaml.h>

#include <limits>
#include <set>
#include <string>
#include <type_traits>
#include <vector>

#include "edgeflight/config/param.hpp"

namespace edgeflight::config {

// Parses YAML text; an empty text is an empty mapping. Throws ConfigError naming `origin`.
YAML::Node parse_yaml(const std::string& text, const std::string& origin);
std::string read_file(const std::string& path);  // ConfigError when it cannot be opened

// Shortest text that reads back as exactly `value` ("0.1", "1.0", "1e-05").
std::string number_text(double value);
std::string number_text(float value);

class YamlLoader {
 public:
  YamlLoader(const YAML::Node& root, std::string origin);

  template <typename T>
  void operator()(const char* name, T& field, const Param& = {}) {
    const YAML::Node n = child(name);
    if (!n) return;
    const std::string key = path_.path(name);
    if constexpr (is_std_array<T>) {
      if (!n.IsSequence() || n.size() != field.size()) {
        fail(key, "expected a list of " + std::to_string(field.size()) + " numbers, got " + describe(n));
      }
      for (std::size_t i = 0; i < field.size(); ++i) read(n[i], key + "[" + std::to_string(i) + "]", field[i]);
    } else {
      read(n, key, field);
    }
  }
  template <typename E>
  void choice(const char* name, E& field, std::initializer_list<Choice<std::type_identity_t<E>>> choices,
              const Param& = {}) {
    const YAML::Node n = child(name);
    if (!n) return;
    const std::string text = n.IsScalar() ? n.Scalar() : describe(n);
    std::string allowed;
    for (const auto& c : choices) {
      if (text == c.name) {
        field = c.value;
        return;
      }
      allowed += (allowed.empty() ? "" : "|") + std::string(c.name);
    }
    fail(path_.path(name), "'" + text + "' is not " + allowed);
  }
  template <typename S>
  void section(const char* name, S& sub) {
    enter(name);
    sub.visit(*this);
    leave();
  }
  template <typename F>
  void group(const char* name, F&& body) {
    enter(name);
    body();
    leave();
  }
  template <typename T>
  void check(const char*, const T&, bool, const char*) {}

  // Throws naming every key of the file that no visit() declared (call after visiting the root).
  void reject_unknown();

 private:
  struct Level {
    YAML::Node node;  // a mapping, or undefined / null when the file has nothing here
    std::set<std::string> declared;
  };
  YAML::Node child(const char* name);
  void enter(const char* name);
  void leave();
  void collect_unknown(const Level& level);
  [[noreturn]] void fail(const std::string& key, const std::string& why) const;
  static std::string describe(const YAML::Node& n);

  template <typename T>
  void read(const YAML::Node& n, const std::string& key, T& field) {
    if (!n.IsScalar()) fail(key, "cannot read " + describe(n) + " as " + type_name<T>());
    const std::string& s = n.Scalar();
    try {
      if constexpr (std::is_same_v<T, bool>) {
        field = n.as<bool>();
      } else if constexpr (std::is_integral_v<T> && std::is_unsigned_v<T>) {
        if (!s.empty() && s[0] == '-') fail(key, "value " + s + " does not fit the key's type (non-negative integer)");
        const auto wide = n.as<unsigned long long>();
        if (wide > std::numeric_limits<T>::max()) fail(key, "value " + s + " does not fit the key's type");
        field = static_cast<T>(wide);
      } else if constexpr (std::is_integral_v<T>) {
        const auto wide = n.as<long long>();
        if (wide < std::numeric_limits<T>::min() || wide > std::numeric_limits<T>::max()) {
          fail(key, "value " + s + " does not fit the key's type");
        }
        field = static_cast<T>(wide);
      } else if constexpr (std::is_same_v<T, std::string>) {
        field = s;
      } else {
        field = n.as<T>();
      }
    } catch (const YAML::Exception&) {
      fail(key, "cannot read '" + s + "' as " + type_name<T>());
    }
  }
  template <typename T>
  static const char* type_name() {
    if constexpr (std::is_same_v<T, bool>) return "a boolean (true|false)";
    else if constexpr (std::is_integral_v<T>) return "an integer";
    else if constexpr (std::is_floating_point_v<T>) return "a number";
    else return "a string";
  }

  std::string origin_;
  PathStack path_;
  std::vector<Level> levels_;
  std::vector<std::string> unknown_;
};

// Writes the configuration as YAML, every key with its unit, range and doc as a comment.
class YamlPrinter {
 public:
  template <typename T>
  void operator()(const char* name, const T& field, const Param& p = {}) {
    line(name, value_text(field), p, "");
  }
  template <typename E>
  void choice(const char* name, const E& field, std::initializer_list<Choice<std::type_identity_t<E>>> choices,
              const Param& p = {}) {
    std::string value, allowed;
    for (const auto& c : choices) {
      if (c.value == field) value = c.name;
      allowed += (allowed.empty() ? "" : "|") + std::string(c.name);
    }
    line(name, value, p, allowed);
  }
  template <typename S>
  void section(const char* name, const S& sub) {
    open(name);
    const_cast<S&>(sub).visit(*this);  // visit() only reads through a printer
    indent_ -= 2;
  }
  template <typename F>
  void group(const char* name, F&& body) {
    open(name);
    body();
    indent_ -= 2;
  }
  template <typename T>
  void check(const char*, const T&, bool, const char*) {}

  const std::string& text() const { return out_; }

 private:
  static std::string value_text(bool v) { return v ? "true" : "false"; }
  static std::string value_text(double v) { return number_text(v); }
  static std::string value_text(float v) { return number_text(v); }
  static std::string value_text(const std::string& v);
  template <typename T>
  static std::string value_text(const T& v) {
    if constexpr (is_std_array<T>) {
      std::string s = "[";
      for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + value_text(v[i]);
      return s + "]";
    } else {
      static_assert(std::is_integral_v<T>, "unsupported configuration value type");
      return std::to_string(v);
    }
  }
  void line(const char* name, const std::string& value, const Param& p, const std::string& allowed);
  void open(const char* name);

  std::string out_;
  int indent_ = 0;
};

// Overrides `cfg` with the keys of YAML `text` (below `prefix`, dotted, when not empty), rejects
// unknown keys. Does not validate: command-line overrides may still follow.
template <typename T>
void load_yaml(const std::string& text, const std::string& origin, T& cfg) {
  YamlLoader loader(parse_yaml(text, origin), origin);
  cfg.visit(loader);
  loader.reject_unknown();
}

template <typename T>
void load_yaml_file(const std::string& path, T& cfg) {
  load_yaml(read_file(path), path, cfg);
}

template <typename T>
std::string to_yaml(const T& cfg) {
  YamlPrinter p;
  const_cast<T&>(cfg).visit(p);
  return p.text();
}

}  // namespace edgeflight::config
