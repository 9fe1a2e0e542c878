#include "recording.hpp"
namespace edgeflight::efctl::recording {
void add_export_command(CLI::App&) {}
}
