#pragma once
#include <CLI/CLI.hpp>

namespace edgeflight::efctl {
// topics, echo, hz: the live-domain inspection commands.
void add_inspection_commands(CLI::App& app);
// record, info, recover, play, export, report (recording.hpp).
void add_recording_commands(CLI::App& app);
// Set by a subcommand's callback; main returns it.
int& exit_status();
}  // namespace edgeflight::efctl
