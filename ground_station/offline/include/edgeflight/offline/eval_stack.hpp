#pragma once
// `efctl eval --stack`: a take played through the real services over DDS (hw_bridge dataset ->
// edgeflow_service -> controller_service, recorded by efctl record), the controller's published
// control/velocity scored like the offline "EdgeFlow filtered" row (README.md, "The whole stack").
#include <string>
#include <vector>

#include "edgeflight/offline/eval.hpp"

namespace edgeflight::offline {

struct StackOptions {
  int domain = 232;            // DDS domain of the run (one take at a time)
  double rate = 1.0;           // replay speed (stamps keep the recorded intervals at any rate)
  std::string bin_dir;         // empty: EF_BIN_DIR, else the folder of the running program
  std::string controller_config;  // controller_service --config (empty: its defaults)
};

struct StackRun {
  MethodResult velocity;       // "stack (controller, live DDS)", on the take's frames
  int published = 0;           // control/velocity messages recorded
  int matched = 0;             // ... whose source stamp is one of the take's frames
  int missing_common = 0;      // frames of the offline score with no recorded estimate
};

// Plays take `t` (already evaluated offline with `options`) through the stack and scores it on
// the take's common frames that got an estimate. Throws std::runtime_error with one line (binary
// missing, a child failing, nothing recorded); every child is stopped on every way out.
StackRun run_stack_take(const TakeResult& t, const EvalOptions& options, const StackOptions& stack);

// The stack rows pooled like pooled_metrics: over each take's scored frames that got an estimate.
AxisMetrics pooled_stack_metrics(const std::vector<TakeResult>& takes, const std::vector<StackRun>& runs);

}  // namespace edgeflight::offline
