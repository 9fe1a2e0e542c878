#pragma once
// efctl record / info / recover / play / export / report: DDS traffic to and from MCAP files.
#include <CLI/CLI.hpp>

#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "edgeflight/mcap/mcap.hpp"
#include "edgeflight/runtime/app.hpp"

namespace edgeflight::efctl {

void add_recording_commands(CLI::App& app);

namespace recording {

// Runs `body` after logging is set up; an exception becomes one line on stderr and exit status 1.
int run_logged(const runtime::CommonOptions& common, const char* command, const std::function<int()>& body);

// A topic matches a glob pattern when the pattern matches its full name or its name without the
// "<vehicle>/" prefix (so "hw/*" selects pocket1/hw/imu). No patterns: everything matches.
bool topic_matches(const std::vector<std::string>& patterns, const std::string& topic, const std::string& vehicle);

// Same idea for the offline commands: T equals the channel's topic or its part after the first '/'.
bool topic_is(const std::string& wanted, const std::string& topic);

// Opens `file` for `command` (e.g. "export"); on failure prints "efctl <command>: <file>: <why>".
bool open_recording(mcap::Reader& reader, const std::string& file, const char* command);

// Exit status of a reading command that did its job but could not read everything: the data
// lost is never hidden behind 0 (unless the user said --tolerate-damage).
inline constexpr int kExitDataLost = 3;

// Every readable message in log-time order (see mcap::Reader::read: damaged chunks are skipped
// and counted). Each problem is printed as it is met: "efctl COMMAND: FILE: warning: ...".
mcap::ReadReport read_messages(const mcap::Reader& reader, const mcap::MessageCallback& cb, const char* command,
                               const std::string& file);

// Prints the one line every reading command ends with (on stderr)
//   efctl COMMAND: FILE: messages: read R, lost L (+ an unknown number); damaged chunks K[; the file is unfinished]
// and returns the exit status: 1 when no message was readable (never a report of zeros),
// kExitDataLost when data was lost, or the file is unfinished and unfinished_is_loss (0 with
// tolerate_damage), else 0.
int read_status(const mcap::ReadReport& r, const char* command, const std::string& file, bool tolerate_damage,
                bool unfinished_is_loss = true);

// Channel metadata keys the recorder writes and play reads.
inline constexpr const char* kMetaReliability = "reliability";    // "reliable" | "best_effort"
inline constexpr const char* kMetaDurability = "durability";      // "transient_local" | "volatile"
inline constexpr const char* kMetaHistoryDepth = "history_depth"; // writer depth of the preset the QoS matches
// Linear-interpolated percentile p in [0, 100] of `v` (NaN when empty).
double percentile(std::vector<double> v, double p);

// Registration of each command (record.cpp, play.cpp, export.cpp, report.cpp).
void add_record_commands(CLI::App& app);  // record, info, recover
void add_play_command(CLI::App& app);
void add_export_command(CLI::App& app);
void add_report_command(CLI::App& app);

inline constexpr const char* kMetaDdsType = "dds_type";           // type name as announced in discovery

}  // namespace recording
}  // namespace edgeflight::efctl
