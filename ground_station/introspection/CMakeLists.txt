# ef_introspection: IDL type model, CDR v1 decode/encode, text/JSON/CSV printers, values from
# YAML/JSON, field paths.
find_package(ZLIB REQUIRED)
ef_library(ef_introspection
  SOURCES src/type_model.cpp src/value.cpp src/cdr.cpp src/print.cpp src/builtin.cpp
    src/yaml_value.cpp src/field_path.cpp
  DEPS ef_msgs ZLIB::ZLIB yaml-cpp)

ef_test(introspection_test
  SOURCES test/introspection_test.cpp test/generated_types_test.cpp test/yaml_value_test.cpp
  DEPS ef_introspection ef_msgs
  LABELS unit)
