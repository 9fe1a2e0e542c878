# Ground-station console: a DDS-free core (fleet model, operator, keys, scripts, text rendering),
# a thin DDS adapter, the ncurses/headless executable, and a fake vehicle for tests.
ef_library(ef_console_core
  SOURCES src/types.cpp src/fleet.cpp src/operator.cpp src/keymap.cpp src/script.cpp src/console.cpp
          src/render.cpp
  PUBLIC_DEPS yaml-cpp)

ef_test(console_core_test
  SOURCES test/fleet_test.cpp test/operator_test.cpp test/keymap_test.cpp test/script_test.cpp
          test/console_test.cpp test/render_test.cpp
  DEPS ef_console_core
  LABELS unit)
