add_subdirectory(plot)
add_subdirectory(introspection)
add_subdirectory(efctl)
