# ef_config: configuration keys declared once per config struct (param.hpp: name, default,
# unit, range, doc) and their validation, with no YAML, so the cores can use it.
# ef_config_yaml: loading those structs from YAML and printing them (--print-config).
ef_library(ef_config SOURCES src/param.cpp)
ef_library(ef_config_yaml SOURCES src/yaml.cpp PUBLIC_DEPS ef_config yaml-cpp)

ef_test(ef_config_test SOURCES test/config_test.cpp DEPS ef_config_yaml LABELS unit)
