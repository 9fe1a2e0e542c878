add_subdirectory(plot)
add_subdirectory(introspection)
add_subdirectory(mcap)
add_subdirectory(efctl)
