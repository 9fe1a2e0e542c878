# Everything operators and analysts run, on top of every other layer.
add_subdirectory(plot)
add_subdirectory(baselines)
add_subdirectory(introspection)
add_subdirectory(offline)
add_subdirectory(mcap)
add_subdirectory(foxglove)
add_subdirectory(efctl)
add_subdirectory(console)
