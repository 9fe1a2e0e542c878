# Controller: de-rotation, velocity estimation, guidance and flight modes.
add_subdirectory(core)
