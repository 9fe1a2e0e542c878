#pragma once
// EdgeFlow configuration overrides from YAML for the offline tools. Keys are the field names of
// edgeflow::Config, at the top level or inside an `edgeflow:` map, e.g.
//   half_window: 7
//   gradient: sobel            # central_difference | sobel
//   subpixel_method: parabola  # parabola | equiangular
//   disparity_offset_px: 3.5
// Any other key is an error naming it; the result is validated (Config::validate()).
#include <string>

#include "edgeflight/edgeflow/edgeflow.hpp"
#include "edgeflight/runtime/config.hpp"

namespace edgeflight::offline {

// Throws std::runtime_error (or std::invalid_argument from validate) with a one-line message.
void apply_config_file(const std::string& path, edgeflow::Config& config);
void apply_config_text(const std::string& yaml_text, const std::string& origin, edgeflow::Config& config);
// Reads the Config keys under `prefix` (e.g. "edgeflow.") without validating or rejecting other
// keys, for services whose YAML has more sections (edgeflow_service: `edgeflow:` and `node:`).
void apply_config_overrides(runtime::YamlOverrides& y, const std::string& prefix, edgeflow::Config& config);

}  // namespace edgeflight::offline
