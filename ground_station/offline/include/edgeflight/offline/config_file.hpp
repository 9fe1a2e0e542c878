#pragma once
// EdgeFlow configuration from YAML for the offline tools (efctl flow / eval). Keys are those
// edgeflow::Config declares (edgeflow.hpp), at the top level or inside an `edgeflow:` map, e.g.
//   half_window: 7
//   gradient: sobel            # central_difference | sobel
//   subpixel_method: parabola  # parabola | equiangular
//   disparity_offset_px: 3.5
// Any other key is an error naming it; the result is validated.
#include <string>

#include "edgeflight/edgeflow/edgeflow.hpp"

namespace edgeflight::offline {

// Throws config::ConfigError with a one-line message; a failed file leaves `config` untouched.
void apply_config_file(const std::string& path, edgeflow::Config& config);
void apply_config_text(const std::string& yaml_text, const std::string& origin, edgeflow::Config& config);
// The configuration as YAML under `edgeflow:`, with each key's unit, range and doc as a
// comment; apply_config_* accept it back (--print-config).
std::string config_yaml(const edgeflow::Config& config);

}  // namespace edgeflight::offline
