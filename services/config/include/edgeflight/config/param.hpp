#pragma once
// Configuration keys, declared once per config struct, beside its fields:
//
//   struct GyroConfig {
//     int buffer_size = 512;                 // the default: the in-class initialiser, nowhere else
//     double max_gap_s = 0.02;
//     template <class V> void visit(V& v) {
//       v("buffer_size", buffer_size, {.unit = "samples", .min = 2, .max = 100000, .doc = "IMU samples kept"});
//       v("max_gap_s", max_gap_s, {.unit = "s", .min = 1e-4, .max = 1.0, .doc = "..."});
//     }
//   };
//
// A visitor walks the keys: the validator here (ranges, allowed names), the YAML loader and the
// printer in yaml.hpp. What a visit may declare:
//   v(name, field, Param)               a value: bool, integer, float/double, std::string,
//                                       std::array<double, N> (a YAML list; the range is per element)
//   v.choice(name, field, {{"a", E::kA}, ...}, Param)   an enum, written as one of the names
//   v.section(name, sub)                a nested struct with its own visit (a YAML mapping)
//   v.group(name, [&] { ... })          keys grouped under `name` in the file but not in the struct
//   v.check(name, value, ok, "what")    a cross-field rule on key `name`; "what" says what is
//                                       allowed, `$key` in it names a sibling key by its full path
// This header has no YAML (the cores include it); yaml.hpp is for nodes and tools.
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace edgeflight::config {

// Every configuration error: a bad value, a wrong type, an unknown key, an unreadable file.
class ConfigError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

inline constexpr double kUnbounded = std::numeric_limits<double>::infinity();

// What a key's declaration says beyond its name and default.
struct Param {
  const char* unit = "";        // "" for dimensionless
  double min = -kUnbounded;     // allowed range, inclusive unless the bound is open
  double max = kUnbounded;
  bool min_open = false;        // true: min itself is not allowed
  bool max_open = false;
  const char* doc = "";         // one line
};

template <typename E>
struct Choice {
  const char* name;
  E value;
};

// "[8, 4096]", "(0, 1)", ">= 1", "" when unbounded: how messages and the printer show a range.
std::string range_text(const Param& p);
bool in_range(double value, const Param& p);

template <typename T>
inline constexpr bool is_std_array = false;
template <typename T, std::size_t N>
inline constexpr bool is_std_array<std::array<T, N>> = true;

// Dotted key paths ("node.camera.width_px") for messages.
class PathStack {
 public:
  explicit PathStack(std::string prefix = {}) {
    if (!prefix.empty()) parts_.push_back(std::move(prefix));
  }
  std::string path(const std::string& name) const {
    std::string p;
    for (const auto& s : parts_) p += s + ".";
    return p + name;
  }
  std::string prefix() const { return path(""); }
  void push(const std::string& name) { parts_.push_back(name); }
  void pop() { parts_.pop_back(); }

 private:
  std::vector<std::string> parts_;
};

// Throws ConfigError for the first value outside its declared range or cross-field rule.
class Validator {
 public:
  explicit Validator(std::string prefix = {}) : path_(std::move(prefix)) {}

  template <typename T>
  void operator()(const char* name, const T& field, const Param& p = {}) {
    if constexpr (is_std_array<T>) {
      for (std::size_t i = 0; i < field.size(); ++i) {
        check_number(path_.path(name) + "[" + std::to_string(i) + "]", field[i], p);
      }
    } else if constexpr (std::is_arithmetic_v<T> && !std::is_same_v<T, bool>) {
      check_number(path_.path(name), field, p);
    }
  }
  template <typename E>
  void choice(const char* name, const E& field, std::initializer_list<Choice<std::type_identity_t<E>>> choices,
              const Param& = {}) {
    for (const auto& c : choices) {
      if (c.value == field) return;
    }
    throw ConfigError(path_.path(name) + ": value " + std::to_string(static_cast<long long>(field)) +
                      " is none of the allowed names");
  }
  template <typename S>
  void section(const char* name, const S& sub) {
    path_.push(name);
    const_cast<S&>(sub).visit(*this);  // visit() only reads through a Validator
    path_.pop();
  }
  template <typename F>
  void group(const char* name, F&& body) {
    path_.push(name);
    body();
    path_.pop();
  }
  template <typename T>
  void check(const char* name, const T& value, bool ok, const char* allowed) {
    if (ok) return;
    std::ostringstream os;
    os << path_.path(name) << ": value " << value << " not allowed: " << expand(allowed);
    throw ConfigError(os.str());
  }

 private:
  template <typename T>
  void check_number(const std::string& key, T value, const Param& p) {
    if (in_range(static_cast<double>(value), p)) return;
    std::ostringstream os;
    os << key << ": value " << +value << " outside allowed range " << range_text(p);
    throw ConfigError(os.str());
  }
  std::string expand(const char* allowed) const;  // "$key" -> full path of the sibling key

  PathStack path_;
};

// Validates every key of `cfg` (a struct with visit()); messages name keys below `prefix`.
template <typename T>
void validate(const T& cfg, const std::string& prefix = {}) {
  Validator v(prefix);
  const_cast<T&>(cfg).visit(v);
}

}  // namespace edgeflight::config
