#include "edgeflight/edgeflow/config.hpp"

namespace edgeflight::edgeflow {

int min_histogram_length(const Config& c) { return 2 * (c.half_window + c.search) + 2; }

void Config::validate() const { config::validate(*this); }

}  // namespace edgeflight::edgeflow
