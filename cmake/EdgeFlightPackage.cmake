# What `cmake --install` and the .deb (`./edgeflight package`, CPack) hold besides the user tools
# (every ef_executable without TEST_ONLY installs itself): the message library with its headers
# and a CMake package (find_package(EdgeFlight) -> EdgeFlight::msgs), the IDL, the deploy material
# and the documentation. Included once, after every folder has declared its targets.
include(CMakePackageConfigHelpers)

set(EF_DATA_INSTALL_DIR ${CMAKE_INSTALL_DATADIR}/edgeflight)
set(EF_IDL_INSTALL_DIR ${EF_DATA_INSTALL_DIR}/idl)
set(EF_CMAKE_INSTALL_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/EdgeFlight)

# The message library: EdgeFlight::msgs for other projects.
set_target_properties(ef_msgs PROPERTIES EXPORT_NAME msgs)
install(TARGETS ef_msgs EXPORT EdgeFlightTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
get_target_property(ef_msgs_gen ef_msgs EF_GENERATED_DIR)
get_target_property(ef_msgs_idl ef_msgs EF_IDL_FILES)
install(DIRECTORY ${ef_msgs_gen}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/edgeflight/msgs
        FILES_MATCHING PATTERN "*.h" PATTERN "*.hpp")
install(FILES ${ef_msgs_idl} DESTINATION ${EF_IDL_INSTALL_DIR})
install(EXPORT EdgeFlightTargets NAMESPACE EdgeFlight:: DESTINATION ${EF_CMAKE_INSTALL_DIR})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/EdgeFlightConfig.cmake.in
  ${PROJECT_BINARY_DIR}/EdgeFlightConfig.cmake
  INSTALL_DESTINATION ${EF_CMAKE_INSTALL_DIR}
  PATH_VARS EF_IDL_INSTALL_DIR)
# 0.x: a new minor version may change the types.
write_basic_package_version_file(${PROJECT_BINARY_DIR}/EdgeFlightConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/EdgeFlightConfig.cmake ${PROJECT_BINARY_DIR}/EdgeFlightConfigVersion.cmake
        DESTINATION ${EF_CMAKE_INSTALL_DIR})

# deploy/ as it is (profiles, configs, the launch script and flights, scripts, the PKI script and
# whatever folder is added there) into share/edgeflight/; never key or certificate material.
install(DIRECTORY ${PROJECT_SOURCE_DIR}/deploy/ DESTINATION ${EF_DATA_INSTALL_DIR}
        USE_SOURCE_PERMISSIONS
        PATTERN "*.pem" EXCLUDE PATTERN "*.key" EXCLUDE PATTERN "*.p12" EXCLUDE
        PATTERN "*.crt" EXCLUDE PATTERN "*.csr" EXCLUDE)

# The documentation: the top README, the license and the READMEs and notes of the installed code,
# each under its folder (share/doc/edgeflight/ground_station/efctl/RECORDING.md, ...).
install(FILES ${PROJECT_SOURCE_DIR}/README.md ${PROJECT_SOURCE_DIR}/LICENSE
        DESTINATION ${CMAKE_INSTALL_DOCDIR})
file(GLOB_RECURSE ef_docs CONFIGURE_DEPENDS RELATIVE ${PROJECT_SOURCE_DIR}
     ${PROJECT_SOURCE_DIR}/idl/*.md ${PROJECT_SOURCE_DIR}/services/*.md
     ${PROJECT_SOURCE_DIR}/hw_bridge/*.md ${PROJECT_SOURCE_DIR}/edgeflow_service/*.md
     ${PROJECT_SOURCE_DIR}/controller_service/*.md ${PROJECT_SOURCE_DIR}/ground_station/*.md)
foreach(doc ${ef_docs})
  get_filename_component(dir ${doc} DIRECTORY)
  install(FILES ${PROJECT_SOURCE_DIR}/${doc} DESTINATION ${CMAKE_INSTALL_DOCDIR}/${dir})
endforeach()

# The .deb: `./edgeflight package`, or cpack -G DEB in a Release build tree.
set(CPACK_PACKAGE_NAME edgeflight)
set(CPACK_PACKAGE_VENDOR "EdgeFlight")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
    "EdgeFlow optical-flow velocity estimation and control for pocket drones, on Fast DDS")
set(CPACK_PACKAGE_DESCRIPTION
    "The EdgeFlight flight stack: camera bridge and simulator (hw_bridge), EdgeFlow (edgeflow_service), velocity control (controller_service), the operator console (ground_console) and efctl (live inspection, MCAP recording, replay, reports), with Fast DDS profiles, configurations, the launch script, the IDL and the message library for find_package(EdgeFlight).")
set(CPACK_RESOURCE_FILE_LICENSE ${PROJECT_SOURCE_DIR}/LICENSE)
set(EDGEFLIGHT_PACKAGE_MAINTAINER "EdgeFlight developers" CACHE STRING
    "Maintainer field of the .deb (Name <email>)")
set(CPACK_DEBIAN_PACKAGE_MAINTAINER "${EDGEFLIGHT_PACKAGE_MAINTAINER}")
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
# Depends from the executables' shared libraries (dpkg-shlibdeps); find_package(EdgeFlight)
# also needs the Fast DDS development files.
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "libfastrtps-dev, libfastcdr-dev")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
include(CPack)
