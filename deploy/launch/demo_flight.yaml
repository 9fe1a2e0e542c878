# The demo's flight (about 70 s): the paper's experiment in short — take-off hover, sideways
# steps both ways, a forward/back pair, then landing. Velocity is [vx, vy] in the body frame B
# (x forward, y right) [m/s]. The full ~370 s version is deploy/scripts/paper_experiment.yaml.
name: demo flight
description: short EdgeFlow closed-loop velocity flight for ./edgeflight demo
steps:
  - {t: 0, command: arm}
  - {t: 2, command: engage}
  - {t: 2, velocity: [0.0, 0.0]}
  - {t: 8, velocity: [0.0, 0.3]}
  - {t: 13, velocity: [0.0, 0.0]}
  - {t: 18, velocity: [0.0, -0.3]}
  - {t: 23, velocity: [0.0, 0.0]}
  - {t: 28, velocity: [0.0, 0.2]}
  - {t: 32, velocity: [0.0, -0.2]}
  - {t: 36, velocity: [0.0, 0.0]}
  - {t: 41, velocity: [0.3, 0.0]}
  - {t: 45, velocity: [0.0, 0.0]}
  - {t: 49, velocity: [-0.3, 0.0]}
  - {t: 53, velocity: [0.0, 0.0]}
  - {t: 58, command: hover}
  - {t: 62, command: land}
  # Keeps the recording going until the vehicle is down (the report lists the touchdown); a
  # no-op when the landing detector has disarmed already.
  - {t: 68, command: disarm}
