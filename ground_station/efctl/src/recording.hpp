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

// Messages in log-time order: through the index when the file has one, else by a tolerant scan
// (an unfinished recording), which is in file order. Returns false with `error` if unreadable.
bool read_messages(const mcap::Reader& reader, const mcap::MessageCallback& cb, std::string& error,
                   bool* used_index = nullptr);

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
