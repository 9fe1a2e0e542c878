# ef_foxglove: what Foxglove needs to show EdgeFlight data: StereoFrame payloads turned into
# foxglove::RawImage payloads (OMG IDL schema + CDR), without allocating once buffers have grown.
ef_library(ef_foxglove
  SOURCES src/raw_image.cpp)

ef_test(ef_foxglove_test
  SOURCES test/raw_image_test.cpp
  DEPS ef_foxglove ef_introspection
  LABELS unit)
