# Helpers for multi-process tests (spawning real executables, reading their output).
ef_library(ef_testsupport SOURCES process.cpp)
