# The Debian package end to end (install_test.sh says what it checks). It runs the installed
# stack on its own DDS domain for a few seconds, so it takes its turn with the other real-time tests.
add_test(NAME install_test
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install_test.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR}
          ${PROJECT_VERSION} ${CMAKE_CURRENT_BINARY_DIR}/work 177)
set_tests_properties(install_test PROPERTIES LABELS integration TIMEOUT 600
  RESOURCE_LOCK realtime_processes ENVIRONMENT "SKIP_DEFAULT_XML_FILE=1")
