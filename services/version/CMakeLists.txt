# The version and build commit of every EdgeFlight binary (--version, recording metadata).
set(EF_VERSION_CPP ${CMAKE_CURRENT_BINARY_DIR}/version.cpp)
add_custom_target(ef_version_stamp
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUTPUT=${EF_VERSION_CPP}
          -DVERSION=${PROJECT_VERSION} -P ${PROJECT_SOURCE_DIR}/cmake/write_version.cmake
  BYPRODUCTS ${EF_VERSION_CPP}
  COMMENT "Stamping the build commit")
ef_library(ef_version SOURCES src/describe.cpp ${EF_VERSION_CPP})
add_dependencies(ef_version ef_version_stamp)
