# ef_foxglove: what Foxglove needs to show EdgeFlight data: StereoFrame payloads turned into
# foxglove::RawImage payloads (OMG IDL schema + CDR), without allocating once buffers have grown,
# and the camera channels an MCAP writer gets beside each StereoFrame channel.
ef_library(ef_foxglove
  SOURCES src/raw_image.cpp src/image_channels.cpp
  PUBLIC_DEPS ef_mcap)

ef_test(ef_foxglove_test
  SOURCES test/raw_image_test.cpp test/image_channels_test.cpp
  DEPS ef_foxglove ef_introspection ef_mcap
  LABELS unit)
