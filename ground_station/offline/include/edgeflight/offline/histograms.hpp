#pragma once
// `efctl flow --histograms PREV CUR`: match two raw edge histograms with the core's own
// local matching (edgeflow/matching.hpp) and trimmed line fit (edgeflow/line_fit.hpp), exactly as
// EdgeFlow::update does for one axis with horizon 1 and no search offset.
#include <cstdint>
#include <string>
#include <vector>

#include "edgeflight/edgeflow/edgeflow.hpp"
#include "edgeflight/edgeflow/line_fit.hpp"

namespace edgeflight::offline {

// Numbers separated by newlines, commas, spaces or tabs; '#' starts a comment. Values must be
// integers in the int32 range (histograms are integer edge sums). False + error naming the
// 1-based value index and the text on failure.
bool parse_histogram_text(const std::string& text, std::vector<edgeflow::HistValue>& out, std::string& error);
bool read_histogram_file(const std::string& path, std::vector<edgeflow::HistValue>& out, std::string& error);

struct HistogramMatch {
  std::vector<float> displacement;   // per 0-based position, 0 where invalid
  std::vector<std::uint8_t> valid;   // match validity (window and search inside the histogram)
  edgeflow::LineFit fit;             // fit (ols or trimmed) over the valid positions
};

// False + error for different lengths or out-of-range W / D. `fit`: kOls is the paper's plain
// least-squares line, kTrimmed what the EdgeFlow core uses by default (Config::fit).
bool match_histograms(const std::vector<edgeflow::HistValue>& prev, const std::vector<edgeflow::HistValue>& cur,
                      int half_window, int search, bool subpixel, HistogramMatch& out, std::string& error,
                      edgeflow::LineFitKind fit = edgeflow::LineFitKind::kTrimmed);

std::string histogram_match_text(const HistogramMatch& m);
std::string histogram_match_json(const HistogramMatch& m);

}  // namespace edgeflight::offline
