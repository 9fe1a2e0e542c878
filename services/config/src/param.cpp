#include "edgeflight/config/param.hpp"

#include <charconv>

namespace edgeflight::config {
namespace {
// Plain decimals ("100000", "0.0001") unless the shortest form is much shorter (1e-09).
std::string bound_text(double v) {
  char buf[400];
  auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::fixed);
  if (r.ec == std::errc() && r.ptr - buf <= 10) return std::string(buf, r.ptr);
  r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}
}  // namespace

bool in_range(double value, const Param& p) {
  if (!std::isfinite(value)) return false;
  const bool lo_ok = p.min_open ? value > p.min : value >= p.min;
  const bool hi_ok = p.max_open ? value < p.max : value <= p.max;
  return lo_ok && hi_ok;
}

std::string range_text(const Param& p) {
  const bool lo = std::isfinite(p.min), hi = std::isfinite(p.max);
  if (lo && hi) {
    return std::string(p.min_open ? "(" : "[") + bound_text(p.min) + ", " + bound_text(p.max) + (p.max_open ? ")" : "]");
  }
  if (lo) return std::string(p.min_open ? "> " : ">= ") + bound_text(p.min);
  if (hi) return std::string(p.max_open ? "< " : "<= ") + bound_text(p.max);
  return "";
}

std::string Validator::expand(const char* allowed) const {
  std::string out;
  for (const char* c = allowed; *c != '\0'; ++c) {
    if (*c == '$') {
      out += path_.prefix();
    } else {
      out += *c;
    }
  }
  return out;
}

}  // namespace edgeflight::config
