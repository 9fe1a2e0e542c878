# EdgeFlow algorithm core: no DDS, no logging, no clocks, no per-frame allocation.
ef_library(ef_edgeflow_core
  SOURCES
    src/edgeflow.cpp
    src/histogram.cpp
    src/matching.cpp
    src/line_fit.cpp
    src/stereo.cpp
    src/horizon.cpp
    src/quality.cpp)
