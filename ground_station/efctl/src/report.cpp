#include "recording.hpp"
namespace edgeflight::efctl::recording {
void add_report_command(CLI::App&) {}
}
