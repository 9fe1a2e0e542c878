# Helpers for the tests: child processes for multi-process tests, the dataset lookup.
ef_library(ef_testsupport SOURCES process.cpp dataset.cpp)
target_compile_definitions(ef_testsupport PRIVATE EF_DEFAULT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
