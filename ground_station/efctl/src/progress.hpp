#pragma once
// The live status line of efctl record and play: on stderr (stdout stays for the command's
// result), redrawn in place on a terminal about twice a second. Quiet when stderr is not a
// terminal unless --progress is given (then one line per update, for a log); --no-progress
// silences it everywhere. Log lines printed meanwhile erase the status line first and have it
// redrawn after them, so the two never run into each other.
#include <CLI/CLI.hpp>

#include <cstdint>
#include <memory>
#include <mutex>
#include <string>

namespace edgeflight::efctl::recording {

enum class ProgressMode { kAuto, kOn, kOff };

// --progress / --no-progress on `c`.
void add_progress_flags(CLI::App* c, ProgressMode& mode);

class StatusLine {
 public:
  // Decides once whether to print: kOn, or kAuto with stderr on a terminal.
  explicit StatusLine(ProgressMode mode);
  ~StatusLine();  // finish()
  StatusLine(const StatusLine&) = delete;
  StatusLine& operator=(const StatusLine&) = delete;

  bool enabled() const { return enabled_; }
  // Replaces the line (cut to the terminal's width, so it never wraps).
  void show(const std::string& text);
  // Removes the line from a terminal (what follows is the command's summary) and stops drawing.
  void finish();

 private:
  class LogSink;
  void erase_locked();
  void draw_locked();

  bool enabled_ = false;
  bool terminal_ = false;
  bool finished_ = false;
  std::string text_;
  std::recursive_mutex mutex_;
  std::shared_ptr<LogSink> sink_;  // wraps the default logger's sinks while the line is shown
};

// Messages per second between successive updates.
class RateMeter {
 public:
  double update(std::uint64_t count, std::uint64_t now_ns);

 private:
  bool any_ = false;
  std::uint64_t count_ = 0;
  std::uint64_t at_ns_ = 0;
  double rate_ = 0.0;
};

// "m:ss" or "h:mm:ss" (tenths when `tenths`).
std::string format_clock(double seconds, bool tenths = false);

struct RecordProgress {
  double elapsed_s = 0;
  std::size_t topics = 0;
  std::uint64_t messages = 0;        // written to the file(s)
  std::uint64_t bytes = 0;           // written to the file(s)
  double rate_hz = 0;
  std::uint64_t lost_dds = 0;        // samples DDS reported lost before we took them
  std::uint64_t dropped_queue = 0;   // refused while the writer's queue was full
  std::size_t files = 1;
};
std::string format_record_progress(const RecordProgress& p);

struct PlayProgress {
  double position_s = 0;  // log time of the last message sent, from the recording's first one
  double duration_s = 0;
  double rate = 1;
  std::uint64_t sent = 0;
  std::uint64_t total = 0;  // messages per pass
  std::uint64_t failed = 0;
  std::uint64_t loop = 0;   // passes completed (shown with --loop)
  bool looping = false;
};
std::string format_play_progress(const PlayProgress& p);

}  // namespace edgeflight::efctl::recording
