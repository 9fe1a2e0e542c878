# The bottom layer every process shares: the DDS runtime and the small DDS-free libraries that
# more than one service needs (so that no service includes another's code).
add_subdirectory(version)
add_subdirectory(config)
add_subdirectory(runtime)
add_subdirectory(geometry)
add_subdirectory(commands)
