#include "edgeflight/offline/histograms.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>

#include "edgeflight/edgeflow/matching.hpp"

namespace edgeflight::offline {
namespace {

std::string num(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[48];
  std::snprintf(buf, sizeof(buf), "%.6g", v);
  return buf;
}

}  // namespace

bool parse_histogram_text(const std::string& text, std::vector<edgeflow::HistValue>& out, std::string& error) {
  out.clear();
  std::size_t i = 0;
  const std::size_t n = text.size();
  const auto sep = [](char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == ','; };
  while (i < n) {
    if (text[i] == '#') {
      while (i < n && text[i] != '\n') ++i;
      continue;
    }
    if (sep(text[i])) {
      ++i;
      continue;
    }
    std::size_t j = i;
    while (j < n && !sep(text[j]) && text[j] != '#') ++j;
    const std::string tok = text.substr(i, j - i);
    double v = 0.0;
    const auto r = std::from_chars(tok.data(), tok.data() + tok.size(), v);
    const std::string where = "value " + std::to_string(out.size() + 1) + " '" + tok + "'";
    if (r.ec != std::errc() || r.ptr != tok.data() + tok.size() || !std::isfinite(v)) {
      error = where + " is not a number";
      return false;
    }
    if (v != std::floor(v) || v < std::numeric_limits<edgeflow::HistValue>::min() ||
        v > std::numeric_limits<edgeflow::HistValue>::max()) {
      error = where + " is not an integer in the int32 range (histograms are integer edge sums)";
      return false;
    }
    out.push_back(static_cast<edgeflow::HistValue>(v));
    i = j;
  }
  if (out.empty()) {
    error = "no values";
    return false;
  }
  return true;
}

bool read_histogram_file(const std::string& path, std::vector<edgeflow::HistValue>& out, std::string& error) {
  std::ifstream f(path);
  if (!f) {
    error = path + ": cannot open";
    return false;
  }
  std::stringstream ss;
  ss << f.rdbuf();
  if (!parse_histogram_text(ss.str(), out, error)) {
    error = path + ": " + error;
    return false;
  }
  return true;
}

bool match_histograms(const std::vector<edgeflow::HistValue>& prev, const std::vector<edgeflow::HistValue>& cur,
                      int half_window, int search, bool subpixel, HistogramMatch& out, std::string& error,
                      edgeflow::LineFitKind fit) {
  if (prev.size() != cur.size()) {
    error = "histograms differ in length (" + std::to_string(prev.size()) + " vs " + std::to_string(cur.size()) + ")";
    return false;
  }
  if (half_window < 1 || half_window > edgeflow::kMaxHalfWindow) {
    error = "--half-window " + std::to_string(half_window) + " outside [1, " + std::to_string(edgeflow::kMaxHalfWindow) + "]";
    return false;
  }
  if (search < 1 || search > edgeflow::kMaxSearch) {
    error = "--search " + std::to_string(search) + " outside [1, " + std::to_string(edgeflow::kMaxSearch) + "]";
    return false;
  }
  const int len = static_cast<int>(prev.size());
  out.displacement.assign(prev.size(), 0.f);
  out.valid.assign(prev.size(), 0);
  edgeflow::MatchParams mp;
  mp.half_window = half_window;
  mp.search = search;
  mp.subpixel = subpixel;
  edgeflow::match_local(prev.data(), cur.data(), len, mp, out.displacement.data(), out.valid.data(), nullptr);
  std::vector<std::uint8_t> used = out.valid;  // the trimmed fit drops outliers from its own copy
  out.fit = fit == edgeflow::LineFitKind::kTrimmed ? edgeflow::fit_line_trimmed(out.displacement.data(), used.data(), len)
                                                   : edgeflow::fit_line(out.displacement.data(), used.data(), len);
  return true;
}

std::string histogram_match_text(const HistogramMatch& m) {
  std::ostringstream os;
  os << "# position displacement_px valid\n";
  for (std::size_t i = 0; i < m.displacement.size(); ++i) {
    os << i << ' ' << num(m.displacement[i]) << ' ' << static_cast<int>(m.valid[i]) << '\n';
  }
  if (m.fit.valid) {
    os << "slope " << num(m.fit.slope) << "\nintercept " << num(m.fit.intercept) << "\nflow " << num(m.fit.centre_value)
       << '\n';
  } else {
    os << "slope n/a\nintercept n/a\nflow n/a\n# fit invalid: fewer than 2 valid positions\n";
  }
  return os.str();
}

std::string histogram_match_json(const HistogramMatch& m) {
  std::ostringstream os;
  os << "{\"displacement\":[";
  for (std::size_t i = 0; i < m.displacement.size(); ++i) os << (i ? "," : "") << num(m.displacement[i]);
  os << "],\"valid\":[";
  for (std::size_t i = 0; i < m.valid.size(); ++i) os << (i ? "," : "") << (m.valid[i] ? "true" : "false");
  os << "],\"slope\":" << (m.fit.valid ? num(m.fit.slope) : "null")
     << ",\"intercept\":" << (m.fit.valid ? num(m.fit.intercept) : "null")
     << ",\"flow\":" << (m.fit.valid ? num(m.fit.centre_value) : "null") << "}\n";
  return os.str();
}

}  // namespace edgeflight::offline
