# ef_baselines: the OpenCV optical-flow baselines (Lucas-Kanade, DIS) for `efctl eval` and
# edgeflow_bench. Only with OpenCV (EDGEFLIGHT_BUILD_BASELINES, ./edgeflight setup --with-baselines);
# users test `if(TARGET ef_baselines)` and get EF_HAVE_BASELINES defined by linking it.
if(EF_HAVE_BASELINES)
  ef_library(ef_baselines SOURCES src/optical_flow.cpp)
  target_include_directories(ef_baselines SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
  target_link_libraries(ef_baselines PRIVATE ${OpenCV_LIBS})
  target_compile_definitions(ef_baselines INTERFACE EF_HAVE_BASELINES)
endif()
