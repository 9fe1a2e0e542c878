# Topic types, generated with fastddsgen at build time into the build tree (never committed).
set(EF_IDL_FILES
  StereoFrame ImuSample GroundTruth EdgeFlowResult VelocityEstimate
  AttitudeSetpoint ControllerStatus VelocityReference Command Heartbeat NodeInfo)
ef_idl_library(ef_msgs ${EF_IDL_FILES})
