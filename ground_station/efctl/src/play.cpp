#include "recording.hpp"
namespace edgeflight::efctl::recording {
void add_play_command(CLI::App&) {}
}
