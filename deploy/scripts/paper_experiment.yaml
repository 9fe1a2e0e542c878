# The paper's closed-loop pocket-drone experiment (McGuire et al., ICRA 2016, Sec. IV-D,
# Fig. 9): a ~370 s flight under EdgeFlow velocity control with external speed references,
# mostly sideways (body y) steps, and occasional forward/back (body x) steps that keep the
# drone over the textured mat. The paper does not list the exact references; this script
# follows its description: step amplitudes of 0.2-0.4 m/s, each sideways step undone by an
# opposite one so the drone drifts little.
#
# Run:   ground_console --vehicle pocket1 --script deploy/scripts/paper_experiment.yaml
#        ground_console --vehicle pocket1 --script deploy/scripts/paper_experiment.yaml --headless
# Check: ground_console --script deploy/scripts/paper_experiment.yaml --check
# Velocity is [vx, vy] in the body frame B: x forward, y right [m/s].
name: paper experiment (sideways steps)
description: EdgeFlow closed-loop velocity control, ~370 s, mostly sideways steps
steps:
  - {t: 0, command: arm}
  - {t: 3, command: engage}   # velocity control on EdgeFlow
  - {t: 3, velocity: [0.0, 0.0]}   # hold still first
  # block 1: sideways steps of 0.2 m/s
  - {t: 8, velocity: [0.0, 0.2]}
  - {t: 11, velocity: [0.0, 0.0]}
  - {t: 13, velocity: [0.0, -0.2]}
  - {t: 16, velocity: [0.0, 0.0]}
  - {t: 18, velocity: [0.0, -0.2]}
  - {t: 21, velocity: [0.0, 0.0]}
  - {t: 23, velocity: [0.0, 0.2]}
  - {t: 26, velocity: [0.0, 0.0]}
  - {t: 28, velocity: [0.0, 0.3]}
  - {t: 30, velocity: [0.0, 0.0]}
  - {t: 33, velocity: [0.0, -0.3]}
  - {t: 35, velocity: [0.0, 0.0]}
  # block 2: sideways steps of 0.3 m/s, then forward/back to stay over the mat
  - {t: 38, velocity: [0.0, 0.3]}
  - {t: 41, velocity: [0.0, 0.0]}
  - {t: 43, velocity: [0.0, -0.3]}
  - {t: 46, velocity: [0.0, 0.0]}
  - {t: 48, velocity: [0.0, -0.3]}
  - {t: 51, velocity: [0.0, 0.0]}
  - {t: 53, velocity: [0.0, 0.3]}
  - {t: 56, velocity: [0.0, 0.0]}
  - {t: 58, velocity: [0.2, 0.0]}
  - {t: 60, velocity: [0.0, 0.0]}
  - {t: 62, velocity: [-0.2, 0.0]}
  - {t: 64, velocity: [0.0, 0.0]}
  # block 3: sideways steps of 0.4 m/s
  - {t: 68, velocity: [0.0, 0.4]}
  - {t: 71, velocity: [0.0, 0.0]}
  - {t: 73, velocity: [0.0, -0.4]}
  - {t: 76, velocity: [0.0, 0.0]}
  - {t: 78, velocity: [0.0, -0.4]}
  - {t: 81, velocity: [0.0, 0.0]}
  - {t: 83, velocity: [0.0, 0.4]}
  - {t: 86, velocity: [0.0, 0.0]}
  - {t: 88, velocity: [0.0, 0.2]}
  - {t: 90, velocity: [0.0, 0.0]}
  - {t: 93, velocity: [0.0, -0.2]}
  - {t: 95, velocity: [0.0, 0.0]}
  # block 4: sideways steps of 0.2 m/s, then forward/back to stay over the mat
  - {t: 98, velocity: [0.0, 0.2]}
  - {t: 101, velocity: [0.0, 0.0]}
  - {t: 103, velocity: [0.0, -0.2]}
  - {t: 106, velocity: [0.0, 0.0]}
  - {t: 108, velocity: [0.0, -0.2]}
  - {t: 111, velocity: [0.0, 0.0]}
  - {t: 113, velocity: [0.0, 0.2]}
  - {t: 116, velocity: [0.0, 0.0]}
  - {t: 118, velocity: [0.2, 0.0]}
  - {t: 120, velocity: [0.0, 0.0]}
  - {t: 122, velocity: [-0.2, 0.0]}
  - {t: 124, velocity: [0.0, 0.0]}
  # block 5: sideways steps of 0.3 m/s
  - {t: 128, velocity: [0.0, 0.3]}
  - {t: 131, velocity: [0.0, 0.0]}
  - {t: 133, velocity: [0.0, -0.3]}
  - {t: 136, velocity: [0.0, 0.0]}
  - {t: 138, velocity: [0.0, -0.3]}
  - {t: 141, velocity: [0.0, 0.0]}
  - {t: 143, velocity: [0.0, 0.3]}
  - {t: 146, velocity: [0.0, 0.0]}
  - {t: 148, velocity: [0.0, 0.4]}
  - {t: 150, velocity: [0.0, 0.0]}
  - {t: 153, velocity: [0.0, -0.4]}
  - {t: 155, velocity: [0.0, 0.0]}
  # block 6: sideways steps of 0.4 m/s, then forward/back to stay over the mat
  - {t: 158, velocity: [0.0, 0.4]}
  - {t: 161, velocity: [0.0, 0.0]}
  - {t: 163, velocity: [0.0, -0.4]}
  - {t: 166, velocity: [0.0, 0.0]}
  - {t: 168, velocity: [0.0, -0.4]}
  - {t: 171, velocity: [0.0, 0.0]}
  - {t: 173, velocity: [0.0, 0.4]}
  - {t: 176, velocity: [0.0, 0.0]}
  - {t: 178, velocity: [0.2, 0.0]}
  - {t: 180, velocity: [0.0, 0.0]}
  - {t: 182, velocity: [-0.2, 0.0]}
  - {t: 184, velocity: [0.0, 0.0]}
  # block 7: sideways steps of 0.2 m/s
  - {t: 188, velocity: [0.0, 0.2]}
  - {t: 191, velocity: [0.0, 0.0]}
  - {t: 193, velocity: [0.0, -0.2]}
  - {t: 196, velocity: [0.0, 0.0]}
  - {t: 198, velocity: [0.0, -0.2]}
  - {t: 201, velocity: [0.0, 0.0]}
  - {t: 203, velocity: [0.0, 0.2]}
  - {t: 206, velocity: [0.0, 0.0]}
  - {t: 208, velocity: [0.0, 0.3]}
  - {t: 210, velocity: [0.0, 0.0]}
  - {t: 213, velocity: [0.0, -0.3]}
  - {t: 215, velocity: [0.0, 0.0]}
  # block 8: sideways steps of 0.3 m/s, then forward/back to stay over the mat
  - {t: 218, velocity: [0.0, 0.3]}
  - {t: 221, velocity: [0.0, 0.0]}
  - {t: 223, velocity: [0.0, -0.3]}
  - {t: 226, velocity: [0.0, 0.0]}
  - {t: 228, velocity: [0.0, -0.3]}
  - {t: 231, velocity: [0.0, 0.0]}
  - {t: 233, velocity: [0.0, 0.3]}
  - {t: 236, velocity: [0.0, 0.0]}
  - {t: 238, velocity: [0.2, 0.0]}
  - {t: 240, velocity: [0.0, 0.0]}
  - {t: 242, velocity: [-0.2, 0.0]}
  - {t: 244, velocity: [0.0, 0.0]}
  # block 9: sideways steps of 0.4 m/s
  - {t: 248, velocity: [0.0, 0.4]}
  - {t: 251, velocity: [0.0, 0.0]}
  - {t: 253, velocity: [0.0, -0.4]}
  - {t: 256, velocity: [0.0, 0.0]}
  - {t: 258, velocity: [0.0, -0.4]}
  - {t: 261, velocity: [0.0, 0.0]}
  - {t: 263, velocity: [0.0, 0.4]}
  - {t: 266, velocity: [0.0, 0.0]}
  - {t: 268, velocity: [0.0, 0.2]}
  - {t: 270, velocity: [0.0, 0.0]}
  - {t: 273, velocity: [0.0, -0.2]}
  - {t: 275, velocity: [0.0, 0.0]}
  # block 10: sideways steps of 0.2 m/s, then forward/back to stay over the mat
  - {t: 278, velocity: [0.0, 0.2]}
  - {t: 281, velocity: [0.0, 0.0]}
  - {t: 283, velocity: [0.0, -0.2]}
  - {t: 286, velocity: [0.0, 0.0]}
  - {t: 288, velocity: [0.0, -0.2]}
  - {t: 291, velocity: [0.0, 0.0]}
  - {t: 293, velocity: [0.0, 0.2]}
  - {t: 296, velocity: [0.0, 0.0]}
  - {t: 298, velocity: [0.2, 0.0]}
  - {t: 300, velocity: [0.0, 0.0]}
  - {t: 302, velocity: [-0.2, 0.0]}
  - {t: 304, velocity: [0.0, 0.0]}
  # block 11: sideways steps of 0.3 m/s
  - {t: 308, velocity: [0.0, 0.3]}
  - {t: 311, velocity: [0.0, 0.0]}
  - {t: 313, velocity: [0.0, -0.3]}
  - {t: 316, velocity: [0.0, 0.0]}
  - {t: 318, velocity: [0.0, -0.3]}
  - {t: 321, velocity: [0.0, 0.0]}
  - {t: 323, velocity: [0.0, 0.3]}
  - {t: 326, velocity: [0.0, 0.0]}
  - {t: 328, velocity: [0.0, 0.4]}
  - {t: 330, velocity: [0.0, 0.0]}
  - {t: 333, velocity: [0.0, -0.4]}
  - {t: 335, velocity: [0.0, 0.0]}
  # block 12: sideways steps of 0.4 m/s, then forward/back to stay over the mat
  - {t: 338, velocity: [0.0, 0.4]}
  - {t: 341, velocity: [0.0, 0.0]}
  - {t: 343, velocity: [0.0, -0.4]}
  - {t: 346, velocity: [0.0, 0.0]}
  - {t: 348, velocity: [0.0, -0.4]}
  - {t: 351, velocity: [0.0, 0.0]}
  - {t: 353, velocity: [0.0, 0.4]}
  - {t: 356, velocity: [0.0, 0.0]}
  - {t: 358, velocity: [0.2, 0.0]}
  - {t: 360, velocity: [0.0, 0.0]}
  - {t: 362, velocity: [-0.2, 0.0]}
  - {t: 364, velocity: [0.0, 0.0]}
  - {t: 368, command: hover}
  - {t: 371, command: land}
  - {t: 377, command: disarm}
