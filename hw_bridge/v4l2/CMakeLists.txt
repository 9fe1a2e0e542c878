# ef_v4l2: Video4Linux2 memory-mapped capture and pure gray conversion / area scaling.
ef_library(ef_v4l2
  SOURCES src/convert.cpp src/camera.cpp
  PUBLIC_DEPS ef_config)

ef_test(ef_v4l2_test SOURCES test/convert_test.cpp DEPS ef_v4l2 LABELS unit)
