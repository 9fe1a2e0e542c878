# Multi-process tests over real Fast DDS.
ef_executable(ef_testnode SOURCES testnode.cpp DEPS ef_runtime ef_testsupport TEST_ONLY)

ef_test(dds_integration_test
  SOURCES dds_integration_test.cpp
  DEPS ef_testsupport
  LABELS integration TIMEOUT 600)
add_dependencies(dds_integration_test ef_testnode efctl)

ef_test(edgeflow_service_test
  SOURCES edgeflow_service_test.cpp
  DEPS ef_testsupport ef_runtime
  LABELS integration TIMEOUT 300)
add_dependencies(edgeflow_service_test ef_testnode edgeflow_service)

# ground_console under tmux and in --script --headless mode against a fake vehicle (domains 60-69).
ef_test(console_test
  SOURCES console_test.cpp
  DEPS ef_testsupport
  LABELS integration TIMEOUT 300)
add_dependencies(console_test ground_console console_fake_vehicle)

# controller_service against scripted inputs from controller_test_inputs (domains 50-59).
ef_test(controller_integration_test
  SOURCES controller_integration_test.cpp
  DEPS ef_testsupport ef_runtime
  LABELS integration TIMEOUT 300)
add_dependencies(controller_integration_test controller_service controller_test_inputs)

# hw_bridge sim / dataset / v4l2 as real processes, with edgeflow_service and efctl flow (domains 40-49).
ef_test(hw_bridge_test
  SOURCES hw_bridge_test.cpp
  DEPS ef_testsupport ef_runtime ef_dataset ef_sim
  LABELS integration TIMEOUT 600 DATASET)
add_dependencies(hw_bridge_test hw_bridge edgeflow_service efctl)

ef_test(e2e_test
  SOURCES e2e_test.cpp
  DEPS ef_testsupport ef_runtime
  LABELS integration TIMEOUT 300)
add_dependencies(e2e_test hw_bridge edgeflow_service controller_service ground_console)

# efctl record / info / recover / play / export against real processes (domains 80-89), interop
# with the official MCAP reader (tests/interop), crash safety, replay determinism via edgeflow_service.
ef_executable(recording_test_pub SOURCES recording_test_pub.cpp DEPS ef_runtime ef_introspection TEST_ONLY)
ef_test(recording_test
  SOURCES recording_test.cpp
  DEPS ef_testsupport ef_mcap ef_introspection yaml-cpp
  LABELS integration TIMEOUT 600)
add_dependencies(recording_test recording_test_pub efctl ef_testnode edgeflow_service hw_bridge)

# Metadata of a recording (domains 170-179): each answering service's configuration in force, the
# recorder's own record, stack and script; efctl info and the official MCAP reader read them.
ef_test(recording_metadata_test
  SOURCES recording_metadata_test.cpp
  DEPS ef_testsupport ef_mcap ef_introspection
  LABELS integration TIMEOUT 300)
add_dependencies(recording_metadata_test efctl edgeflow_service controller_service)

# Command authority on the closed loop: three ground_console scripts against sim + EdgeFlow +
# controller (domains 140-149).
ef_test(authority_test
  SOURCES authority_test.cpp
  DEPS ef_testsupport ef_runtime
  LABELS integration TIMEOUT 300)
add_dependencies(authority_test hw_bridge edgeflow_service controller_service ground_console)

# Faults on the closed loop: EdgeFlow killed / restarted, hw_bridge stopped, console killed or
# stopped; touchdown speed and disarm height on the simulator's truth (domains 150-159).
ef_test(failsafe_test
  SOURCES failsafe_test.cpp
  DEPS ef_testsupport ef_runtime
  LABELS integration TIMEOUT 600)
add_dependencies(failsafe_test hw_bridge edgeflow_service controller_service ground_console)

# The closed loop on the simulator's default (realistic) model: 60 s of zero references hold the
# position, de-rotation off is measurably worse (domains 0-9).
ef_test(closed_loop_realism_test
  SOURCES closed_loop_realism_test.cpp
  DEPS ef_testsupport ef_runtime
  LABELS integration TIMEOUT 600)
add_dependencies(closed_loop_realism_test hw_bridge edgeflow_service controller_service ground_console)

# Every executable's --print-config output fed back with --config (no DDS traffic).
ef_test(print_config_test
  SOURCES print_config_test.cpp
  DEPS ef_testsupport ef_dataset
  LABELS integration TIMEOUT 300)
add_dependencies(print_config_test hw_bridge edgeflow_service controller_service ground_console efctl)

# DDS Security: the secured stack flies; strangers, the viewer's writes, an expired identity and
# an impostor from another CA are refused (domains 120-129; makes its PKI with make-pki.sh).
ef_test(security_test
  SOURCES security_test.cpp
  DEPS ef_testsupport ef_runtime
  LABELS integration TIMEOUT 300)
add_dependencies(security_test hw_bridge edgeflow_service controller_service ground_console efctl)

# efctl record --split-size/--split-duration/--exclude and the status line of record and play on a
# pseudo-terminal (python3's pty module), against the logged publisher (domains 160-169).
ef_test(recording_split_test
  SOURCES recording_split_test.cpp
  DEPS ef_testsupport ef_mcap ef_introspection
  LABELS integration TIMEOUT 600)
add_dependencies(recording_split_test recording_test_pub efctl)

# Foxglove on a flight flown by deploy/stacks/sim.yaml (domains 200-209): camera RawImage channels
# through Foxglove's decoder, the shipped layout's topics and paths, export --images.
ef_test(foxglove_test
  SOURCES foxglove_test.cpp
  DEPS ef_testsupport ef_mcap ef_introspection ef_dataset
  LABELS integration TIMEOUT 400)
add_dependencies(foxglove_test efctl hw_bridge edgeflow_service controller_service ground_console)

# efctl pub / nodes / echo --field --csv / report --json --csv against real processes (domains 210-219).
ef_test(shell_tools_test
  SOURCES shell_tools_test.cpp
  DEPS ef_testsupport yaml-cpp
  LABELS integration TIMEOUT 300)
add_dependencies(shell_tools_test efctl ef_testnode)

# ROS 2 wire mode (--ros2, EF_ROS2): discovery names, efctl record --ros2, Foxglove's ROS 2 decoders
# with the generated edgeflight_msgs (tests/interop/verify_ros2.mjs), no matching across modes
# (domains 190-199).
ef_test(ros2_test
  SOURCES ros2_test.cpp
  DEPS ef_testsupport
  LABELS integration TIMEOUT 300)
add_dependencies(ros2_test hw_bridge edgeflow_service controller_service ground_console efctl ef_ros2_package)

# Air and ground stacks on two hosts (network namespaces made by tests/support/netlab, root only):
# multicast discovery, a discovery server, 20 % fragment loss, a 3 s link cut, a discovery-server
# restart (domains 226-229).
ef_test(cross_host_test
  SOURCES cross_host_test.cpp
  DEPS ef_testsupport yaml-cpp
  LABELS integration TIMEOUT 420)
add_dependencies(cross_host_test hw_bridge edgeflow_service controller_service ground_console efctl)

# efctl stats (rates, sizes, IP fragments) and the camera preview on hw_bridge sim (domains 230-232).
ef_test(stats_test
  SOURCES stats_test.cpp
  DEPS ef_testsupport ef_runtime ef_preview yaml-cpp
  LABELS integration TIMEOUT 300)
add_dependencies(stats_test hw_bridge efctl)

# efctl launch with real processes (domains 100-109): restarts and back-off, start conditions, the
# stop in reverse order, prefixed logs, ends_stack, broken stack files, the shipped stacks and units.
ef_test(launch_test
  SOURCES launch_test.cpp
  DEPS ef_testsupport
  LABELS integration TIMEOUT 300)
add_dependencies(launch_test efctl hw_bridge edgeflow_service controller_service ground_console)

# What swarm_test and swarm_bench measure on a running swarm: per-vehicle rates, truth, status,
# the simulators' late ticks; per-process CPU.
ef_library(ef_swarm_probe SOURCES swarm_probe.cpp INCLUDE . PUBLIC_DEPS ef_runtime TEST_ONLY)

# Four vehicles and one ground station from deploy/stacks/swarm.yaml through efctl launch
# (domains 220-225): a reference to pocket3 moves only pocket3; every simulator stays real-time.
ef_test(swarm_test
  SOURCES swarm_test.cpp
  DEPS ef_testsupport ef_swarm_probe ef_sim
  LABELS integration TIMEOUT 300)
add_dependencies(swarm_test efctl hw_bridge edgeflow_service controller_service ground_console)

# deploy/profiles in Fast DDS 2.9: every profile creates a participant, frames over the one-host,
# LAN and LAN-with-peers profiles, discovery server + client + super-client with multicast blocked
# in a network namespace of the test's own (domains 110-113; needs root, nftables, fastdds-tools).
ef_test(profiles_test
  SOURCES profiles_test.cpp
  DEPS ef_testsupport
  LABELS integration TIMEOUT 400)
add_dependencies(profiles_test efctl ef_testnode)

# efctl doctor against real processes (domains 115-119): nodes with versions/hosts, shm leftovers,
# discovery server, multicast blocked/allowed in namespaces of its own, clock offset from heartbeats.
ef_test(doctor_test
  SOURCES doctor_test.cpp
  DEPS ef_testsupport ef_runtime
  LABELS integration TIMEOUT 400)
add_dependencies(doctor_test efctl ef_testnode edgeflow_service controller_service)

# efctl eval --stack: the services on a recorded take over DDS vs the offline filtered row (domains 5-7).
ef_test(eval_stack_test
  SOURCES eval_stack_test.cpp
  DEPS ef_testsupport
  LABELS integration TIMEOUT 900 DATASET)
add_dependencies(eval_stack_test efctl hw_bridge edgeflow_service controller_service)
