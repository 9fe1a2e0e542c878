#include "edgeflight/dataset/stereoboard.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>

namespace edgeflight::dataset {
namespace fs = std::filesystem;

namespace {

constexpr const char* kStereoBoardStamps = "%i.bmp.tme";

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

bool is_image_name(const std::string& name) {
  const std::string l = lower(name);
  const auto ends = [&l](const char* ext) {
    const std::size_t n = std::char_traits<char>::length(ext);
    return l.size() > n && l.compare(l.size() - n, n, ext) == 0;
  };
  return ends(".pgm") || ends(".png") || ends(".bmp");
}

bool parse_double(const std::string& token, double& v) {
  const char* b = token.data();
  const char* e = b + token.size();
  const auto r = std::from_chars(b, e, v);
  return r.ec == std::errc() && r.ptr == e && std::isfinite(v);
}

// Splits the meaningful lines of a stamps file: '#' starts a comment, blank lines skipped.
bool read_stamp_lines(const std::string& path, std::vector<std::vector<std::string>>& rows,
                      std::vector<int>& line_numbers, std::string& error) {
  std::ifstream f(path);
  if (!f) {
    error = path + ": cannot open stamps file";
    return false;
  }
  std::string line;
  int n = 0;
  while (std::getline(f, line)) {
    ++n;
    const auto hash = line.find('#');
    if (hash != std::string::npos) line.erase(hash);
    std::istringstream ss(line);
    std::vector<std::string> tok{std::istream_iterator<std::string>(ss), std::istream_iterator<std::string>()};
    if (tok.empty()) continue;
    rows.push_back(std::move(tok));
    line_numbers.push_back(n);
  }
  return true;
}

// Stamps and byte-identical repeats in one pass over the files.
void scan_frames(Sequence& seq, bool scan_repeats) {
  std::vector<double> stamps;
  stamps.reserve(seq.frames.size());
  for (const FrameEntry& f : seq.frames) stamps.push_back(f.stamp_s);
  seq.median_interval_s = median_positive_interval_s(stamps);
  std::vector<char> prev;
  std::vector<char> cur;
  bool have_prev = false;
  for (std::size_t i = 0; i < seq.frames.size(); ++i) {
    FrameEntry& fr = seq.frames[i];
    if (i > 0 && !(fr.stamp_s > seq.frames[i - 1].stamp_s)) {
      fr.stamp_not_increasing = true;
      ++seq.non_increasing_stamps;
    } else if (i > 0 && fr.stamp_s - seq.frames[i - 1].stamp_s < kShortIntervalFraction * seq.median_interval_s) {
      fr.interval_too_short = true;
      ++seq.short_intervals;
    }
    if (!scan_repeats) continue;
    std::ifstream in(fr.path, std::ios::binary);
    if (!in) {
      fr.unreadable = true;
      ++seq.unreadable_files;
      have_prev = false;
      continue;
    }
    cur.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    if (have_prev && cur == prev) {
      fr.repeated_image = true;
      ++seq.repeated_images;
    }
    prev.swap(cur);
    have_prev = true;
  }
}

bool open_stereoboard(const fs::path& dir, Sequence& out, std::string& error) {
  std::vector<std::vector<std::string>> rows;
  std::vector<int> lines;
  if (!read_stamp_lines((dir / kStereoBoardStamps).string(), rows, lines, error)) return false;
  for (std::size_t k = 0; k < rows.size(); ++k) {
    double t = 0.0;
    if (rows[k].size() != 1 || !parse_double(rows[k][0], t)) {
      error = (dir / kStereoBoardStamps).string() + ":" + std::to_string(lines[k]) + ": expected one stamp [s]";
      return false;
    }
    FrameEntry fr;
    fr.name = std::to_string(k + 1) + ".bmp";
    fr.path = (dir / fr.name).string();
    fr.stamp_s = t;
    if (!fs::exists(fr.path)) {
      // Stamps beyond the last image (logger wrote a stamp, the image never arrived): stop there,
      // and say how many (the loaders print it).
      out.stamps_without_image = static_cast<int>(rows.size() - k);
      break;
    }
    out.frames.push_back(std::move(fr));
  }
  // Images past the last stamp have no time: a velocity needs one, so a stamp file that does not
  // cover the images is an error, not a silently shorter sequence.
  std::size_t uncovered = 0;
  while (fs::exists(dir / (std::to_string(rows.size() + uncovered + 1) + ".bmp"))) ++uncovered;
  if (uncovered > 0) {
    error = (dir / kStereoBoardStamps).string() + ": " + std::to_string(rows.size()) + " stamps for " +
            std::to_string(rows.size() + uncovered) + " images (" + std::to_string(rows.size() + 1) + ".bmp to " +
            std::to_string(rows.size() + uncovered) + ".bmp have no stamp)";
    return false;
  }
  out.layout = Layout::kStereoBoard;
  out.side_by_side = SideBySide::kLeftIsRightHalf;
  if (fs::exists(dir / "position.dat")) out.optitrack_path = (dir / "position.dat").string();
  return true;
}

bool open_generic(const fs::path& dir, const SequenceOptions& options, Sequence& out, std::string& error) {
  std::vector<std::string> images;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.is_regular_file() && is_image_name(e.path().filename().string())) images.push_back(e.path().filename().string());
  }
  if (images.empty()) {
    error = dir.string() + ": no images (*.pgm, *.png, *.bmp)";
    return false;
  }
  std::sort(images.begin(), images.end(), natural_less);
  fs::path stamps;
  if (!options.stamps_file.empty()) {
    stamps = fs::path(options.stamps_file);
    if (stamps.is_relative() && !fs::exists(stamps)) stamps = dir / stamps;
  } else if (fs::exists(dir / "stamps.txt")) {
    stamps = dir / "stamps.txt";
  } else if (fs::exists(dir / "times.txt")) {
    stamps = dir / "times.txt";
  } else {
    const bool board_like = fs::exists(dir / "1.bmp");
    error = dir.string() + ": no stamps file: expected " +
            std::string(board_like ? std::string(kStereoBoardStamps) + " (stereo-board layout: 1.bmp, 2.bmp, ...) or " : "") +
            "stamps.txt or times.txt (generic folder; or name one with --stamps)";
    return false;
  }
  std::vector<std::vector<std::string>> rows;
  std::vector<int> lines;
  if (!read_stamp_lines(stamps.string(), rows, lines, error)) return false;
  if (rows.empty()) {
    error = stamps.string() + ": no stamps";
    return false;
  }
  const std::size_t form = rows[0].size();
  if (form != 1 && form != 2) {
    error = stamps.string() + ":" + std::to_string(lines[0]) + ": expected `STAMP` or `NAME STAMP`";
    return false;
  }
  for (std::size_t k = 0; k < rows.size(); ++k) {
    double t = 0.0;
    if (rows[k].size() != form || !parse_double(rows[k].back(), t)) {
      error = stamps.string() + ":" + std::to_string(lines[k]) + ": expected " + (form == 1 ? "`STAMP`" : "`NAME STAMP`") +
              " like the first entry";
      return false;
    }
    FrameEntry fr;
    if (form == 1) {
      if (k >= images.size()) {
        error = stamps.string() + ": " + std::to_string(rows.size()) + " stamps but only " + std::to_string(images.size()) +
                " images";
        return false;
      }
      fr.name = images[k];
    } else {
      fr.name = rows[k][0];
      if (!fs::exists(dir / fr.name)) {
        error = stamps.string() + ":" + std::to_string(lines[k]) + ": image " + fr.name + " not found";
        return false;
      }
    }
    fr.path = (dir / fr.name).string();
    fr.stamp_s = t;
    out.frames.push_back(std::move(fr));
  }
  if (form == 1 && rows.size() != images.size()) {
    error = stamps.string() + ": " + std::to_string(rows.size()) + " stamps for " + std::to_string(images.size()) + " images";
    return false;
  }
  out.layout = Layout::kGenericFolder;
  out.side_by_side = options.side_by_side;
  if (fs::exists(dir / "position.dat")) out.optitrack_path = (dir / "position.dat").string();
  return true;
}

}  // namespace

const char* to_string(Layout layout) {
  switch (layout) {
    case Layout::kStereoBoard: return "stereo-board";
    case Layout::kGenericFolder: return "generic-folder";
  }
  return "?";
}

bool natural_less(const std::string& a, const std::string& b) {
  std::size_t i = 0, j = 0;
  while (i < a.size() && j < b.size()) {
    const bool da = std::isdigit(static_cast<unsigned char>(a[i])) != 0;
    const bool db = std::isdigit(static_cast<unsigned char>(b[j])) != 0;
    if (da && db) {
      std::size_t ie = i, je = j;
      while (ie < a.size() && std::isdigit(static_cast<unsigned char>(a[ie]))) ++ie;
      while (je < b.size() && std::isdigit(static_cast<unsigned char>(b[je]))) ++je;
      // Compare numerically without overflow: strip leading zeros, then length, then digits.
      std::size_t is = i, js = j;
      while (is + 1 < ie && a[is] == '0') ++is;
      while (js + 1 < je && b[js] == '0') ++js;
      if (ie - is != je - js) return ie - is < je - js;
      const int c = a.compare(is, ie - is, b, js, je - js);
      if (c != 0) return c < 0;
      i = ie;
      j = je;
    } else {
      if (a[i] != b[j]) return a[i] < b[j];
      ++i;
      ++j;
    }
  }
  return a.size() - i < b.size() - j;
}

bool open_sequence(const std::string& dir_str, const SequenceOptions& options, Sequence& out, std::string& error) {
  out = Sequence{};
  std::error_code ec;
  const fs::path dir(dir_str);
  if (!fs::is_directory(dir, ec)) {
    error = dir_str + ": no such directory";
    return false;
  }
  out.dir = dir_str;
  const bool ok = fs::exists(dir / kStereoBoardStamps) ? open_stereoboard(dir, out, error) : open_generic(dir, options, out, error);
  if (!ok) return false;
  if (out.frames.empty()) {
    error = dir_str + ": no images";
    return false;
  }
  scan_frames(out, options.scan_repeats);
  // A stamp now and then that is not after its predecessor is a logger glitch: that frame is
  // skipped (counted). Stamps that mostly run backwards are a broken time base: nothing from them
  // would be a velocity.
  if (out.frames.size() >= 2 && out.non_increasing_stamps * 2 > static_cast<int>(out.frames.size() - 1)) {
    std::size_t first = 1;
    while (first < out.frames.size() && !out.frames[first].stamp_not_increasing) ++first;
    error = dir_str + ": stamps do not increase: " + std::to_string(out.non_increasing_stamps) + " of " +
            std::to_string(out.frames.size() - 1) + " steps go backwards or stand still (first at " +
            out.frames[first].name + ")";
    return false;
  }
  return true;
}

void crop_columns(const GrayImage& src, int x0, int w, GrayImage& dst) {
  dst.width = w;
  dst.height = src.height;
  dst.pixels.resize(static_cast<std::size_t>(w) * static_cast<std::size_t>(src.height));
  for (int y = 0; y < src.height; ++y) {
    const auto* s = src.pixels.data() + static_cast<std::size_t>(y) * static_cast<std::size_t>(src.width) + x0;
    std::copy(s, s + w, dst.pixels.data() + static_cast<std::size_t>(y) * static_cast<std::size_t>(w));
  }
}

bool load_frame(const Sequence& seq, std::size_t i, StereoFrame& out, std::string& error, int expected_width,
                int expected_height) {
  if (i >= seq.frames.size()) {
    error = "frame index " + std::to_string(i) + " out of range (" + std::to_string(seq.frames.size()) + " frames)";
    return false;
  }
  if (!read_image(seq.frames[i].path, out.raw, error)) return false;
  const GrayImage& raw = out.raw;
  if (seq.stereo()) {
    if (raw.width % 2 != 0) {
      error = seq.frames[i].path + ": side-by-side image with odd width " + std::to_string(raw.width);
      return false;
    }
    const int half = raw.width / 2;
    const bool left_is_right = seq.side_by_side == SideBySide::kLeftIsRightHalf;
    crop_columns(raw, left_is_right ? half : 0, half, out.left);
    crop_columns(raw, left_is_right ? 0 : half, half, out.right);
  } else {
    out.left = raw;
    out.right = GrayImage{};
  }
  if ((expected_width > 0 && out.left.width != expected_width) || (expected_height > 0 && out.left.height != expected_height)) {
    error = seq.frames[i].path + ": camera image " + std::to_string(out.left.width) + "x" + std::to_string(out.left.height) +
            " differs from the sequence's " + std::to_string(expected_width) + "x" + std::to_string(expected_height);
    return false;
  }
  return true;
}

double median_positive_interval_s(const std::vector<double>& stamps_s) {
  std::vector<double> steps;
  for (std::size_t i = 1; i < stamps_s.size(); ++i) {
    const double d = stamps_s[i] - stamps_s[i - 1];
    if (d > 0.0) steps.push_back(d);
  }
  if (steps.empty()) return 0.0;
  std::nth_element(steps.begin(), steps.begin() + static_cast<std::ptrdiff_t>(steps.size() / 2), steps.end());
  return steps[steps.size() / 2];
}

}  // namespace edgeflight::dataset
