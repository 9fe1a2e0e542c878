#pragma once
// `efctl eval --ablation`: every addition of the EdgeFlow core beyond the paper's plain method,
// switched on over the paper baseline and switched off from the configured core (or on, where
// the core has it off), each scored with the calibration protocol (protocol.hpp) per take and
// pooled.
#include <string>
#include <vector>

#include "edgeflight/edgeflow/config.hpp"
#include "edgeflight/offline/protocol.hpp"

namespace edgeflight::offline {

struct Addition {
  const char* name;
  // Copies this addition's fields from `from` into `to` (paper -> full switches it on, full ->
  // paper switches it off).
  void (*copy)(const edgeflow::Config& from, edgeflow::Config& to);
  // Whether `c` has it on.
  bool (*on)(const edgeflow::Config& c);
  // Switches it on in `c` with the values it was designed with (the Config defaults, or
  // Config::kBandCompensationDesignFraction): the table's "on" side for an addition the
  // configured core has off.
  void (*enable)(edgeflow::Config& c);
};

// The additions, in the order of the table.
const std::vector<Addition>& additions();

// `full` with every addition it has off switched on (enable()).
edgeflow::Config every_addition_on(const edgeflow::Config& full);

struct AblationVariant {
  std::string name;  // "paper", "paper + X", "full", "full - X" (or "full + X" where full has X off)
  edgeflow::Config config;
};

// paper, paper + each addition, full, full -/+ each addition. `full` is the configuration in
// force (the defaults or --config); the paper's fields come from paper_method_config(full); an
// addition that full has off is switched on with its enable() values, over the paper and over
// full alike.
std::vector<AblationVariant> ablation_variants(const edgeflow::Config& full);

// Every variant of ablation_variants(options.config) scored on `dirs` with the protocol: a
// Markdown table (variant, take, frames, MSE and NMXM per axis; pooled rows), then per addition
// the change of the pooled figures it makes on each side. Throws std::runtime_error like
// evaluate_take.
std::string ablation_table(const std::vector<std::string>& dirs, const EvalOptions& options, CalibrationProtocol protocol,
                           const Sessions& sessions, double window_s);

}  // namespace edgeflight::offline
