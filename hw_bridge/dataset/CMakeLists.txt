# ef_dataset: image file IO and recorded-sequence readers (stereo board, generic folders, OptiTrack).
ef_library(ef_dataset
  SOURCES src/image_io.cpp src/stereoboard.cpp src/optitrack.cpp
  PUBLIC_DEPS ef_config PNG::PNG)

ef_test(ef_dataset_image_io_test SOURCES test/image_io_test.cpp DEPS ef_dataset PNG::PNG LABELS unit DATASET)
ef_test(ef_dataset_sequence_test SOURCES test/sequence_test.cpp DEPS ef_dataset LABELS unit DATASET)
