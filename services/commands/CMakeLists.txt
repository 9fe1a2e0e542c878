# ef_commands: the commands a ground station sends a vehicle (kind and name), shared by the
# controller (which obeys them) and the ground tools (which send and show them). Plain C++.
ef_library(ef_commands SOURCES src/command_kind.cpp)

ef_test(ef_commands_test SOURCES test/command_kind_test.cpp DEPS ef_commands LABELS unit)
