#pragma once
// The paper's plain method (McGuire et al., "Local Histogram Matching for Efficient Optical Flow
// Computation Applied to Velocity Estimation on Pocket Drones", ICRA 2016, Sec. II) as an EdgeFlow
// configuration: the baseline every addition of the core is measured against (`efctl eval
// --method paper`, `efctl eval --ablation`).
#include "edgeflight/edgeflow/config.hpp"

namespace edgeflight::offline {

// The method's fields set as the paper describes them; the board's fields (image size, fields of
// view, baseline, disparity range and offset, quality scales) are taken from `board`.
edgeflow::Config paper_method_config(const edgeflow::Config& board);

}  // namespace edgeflight::offline
