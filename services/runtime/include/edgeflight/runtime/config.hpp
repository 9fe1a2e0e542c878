#pragma once
// Configuration: defaults live only in the config structs (in-class initialisers); a YAML file
// only overrides. Every key read is type-checked; keys nobody asked for are reported, so a typo
// in a config file is an error at start-up instead of a silently ignored setting.
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <limits>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <type_traits>

namespace edgeflight::runtime {

class ConfigError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

// Throws ConfigError "key: value V outside [lo, hi]" — the format every validate() uses.
template <typename T>
void require_range(const std::string& key, T value, T lo, T hi) {
  bool ok = value >= lo && value <= hi;
  if constexpr (std::is_floating_point_v<T>) ok = ok && std::isfinite(value);
  if (!ok) {
    std::ostringstream os;
    os << key << ": value " << value << " outside allowed range [" << lo << ", " << hi << "]";
    throw ConfigError(os.str());
  }
}

class YamlOverrides {
 public:
  YamlOverrides() = default;  // no file: every get() keeps the default
  static YamlOverrides from_file(const std::string& path);
  static YamlOverrides from_string(const std::string& text, const std::string& origin = "<string>");

  // Overrides `value` with the node at dotted `key` (e.g. "edgeflow.half_window") if present.
  template <typename T>
  void get(const std::string& key, T& value) {
    const YAML::Node node = find(key);
    if (!node) return;
    used_.insert(key);
    try {
      if constexpr (std::is_same_v<T, bool>) {
        value = node.as<bool>();
      } else if constexpr (std::is_integral_v<T>) {
        const auto wide = node.as<long long>();
        if (wide < static_cast<long long>(std::numeric_limits<T>::min()) ||
            static_cast<unsigned long long>(wide) >
                static_cast<unsigned long long>(std::numeric_limits<T>::max())) {
          throw ConfigError(origin_ + ": " + key + ": value " + node.as<std::string>() +
                            " does not fit the field's type");
        }
        value = static_cast<T>(wide);
      } else {
        value = node.as<T>();
      }
    } catch (const YAML::Exception&) {
      throw ConfigError(origin_ + ": " + key + ": cannot read '" + scalar_text(node) + "' as " +
                        type_name<T>());
    }
  }

  // Throws naming every key present in the file that no get() asked for.
  void reject_unknown() const;
  bool empty() const { return !root_ || root_.IsNull(); }
  const std::string& origin() const { return origin_; }

 private:
  YAML::Node find(const std::string& dotted) const;
  static std::string scalar_text(const YAML::Node& n);
  template <typename T>
  static const char* type_name() {
    if constexpr (std::is_same_v<T, bool>) return "a boolean";
    else if constexpr (std::is_integral_v<T>) return "an integer";
    else if constexpr (std::is_floating_point_v<T>) return "a number";
    else return "a string";
  }
  void collect_leaves(const YAML::Node& n, const std::string& prefix, std::set<std::string>& out) const;

  YAML::Node root_;
  std::string origin_ = "<none>";
  std::set<std::string> used_;
};

}  // namespace edgeflight::runtime
