# ef_geometry: camera geometry (mounting, rotational flow, velocity from flow), gyro integration
# over frame intervals and over each axis's flow horizon. Plain
# C++ + Eigen, shared by the services that need them.
ef_library(ef_geometry
  SOURCES src/camera_model.cpp src/gyro_integrator.cpp src/horizon_rotation.cpp
  PUBLIC_DEPS ef_config Eigen3::Eigen)

ef_test(ef_geometry_test SOURCES test/camera_model_test.cpp test/gyro_integrator_test.cpp
    test/horizon_rotation_test.cpp
  DEPS ef_geometry ef_testsupport LABELS unit)
