#pragma once
// Plain data exchanged with the simulator. Times are integer nanoseconds on the simulator clock
// (SimConfig::start_time_ns at the initial state). Field names carry frames and units.

#include <array>
#include <cstdint>

#include <Eigen/Core>

namespace edgeflight::sim {

// Inner-loop reference, as carried by the AttitudeSetpoint topic.
struct AttitudeSetpoint {
  std::uint64_t stamp_ns = 0;   // simulator time the set-point is valid from (usually: received)
  double roll_rad = 0.0;        // about x_B
  double pitch_rad = 0.0;       // about y_B
  double yaw_rate_rad_s = 0.0;  // rate of the ZYX yaw angle
  double height_ref_m = 1.0;    // height of the body origin above the ground to hold
  bool armed = false;           // false: the motors spin down, the vehicle falls
};

// Rigid-body pose of B in W.
struct BodyPose {
  Eigen::Vector3d p_WB_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d rpy_rad = Eigen::Vector3d::Zero();  // ZYX Euler angles of B in W
};

// Pose of one camera: R_WC rotates camera-frame vectors into W; p_WC_m is its optical centre.
struct CameraPose {
  Eigen::Matrix3d R_WC = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p_WC_m = Eigen::Vector3d::Zero();
};

struct ImuSample {
  std::uint64_t stamp_ns = 0;
  std::uint32_t seq = 0;
  std::array<double, 3> gyro_rad_s{};   // w_B plus bias and noise
  std::array<double, 3> accel_m_s2{};   // specific force in B plus bias and noise
};

struct GroundTruth {
  enum class Trigger : std::uint8_t { kImu, kCamera };  // which sensor instant this is for
  std::uint64_t stamp_ns = 0;
  std::uint32_t seq = 0;                 // counts all truth samples, both triggers
  Trigger trigger = Trigger::kImu;
  std::uint32_t sensor_seq = 0;          // seq of the IMU sample or frame at the same instant
  std::array<double, 3> p_W_m{};         // body origin in W
  std::array<double, 3> v_W_m_s{};
  std::array<double, 3> v_B_m_s{};
  std::array<double, 4> q_WB{1.0, 0.0, 0.0, 0.0};  // w, x, y, z; rotates B vectors into W
  std::array<double, 3> rpy_rad{};       // ZYX roll, pitch, yaw of B in W
  std::array<double, 3> w_B_rad_s{};     // true body rates
  double height_m = 0.0;                 // stereo-rig centre above the ground plane (vertical)
  bool on_ground = false;                // standing on the floor (at rest, level)
  double touchdown_speed_m_s = 0.0;      // downward speed at the most recent touchdown; 0 before any
};

// A rendered stereo pair. The pixel pointers belong to the simulator and stay valid only
// during the callback that delivers the view.
struct StereoFrameView {
  std::uint64_t stamp_ns = 0;   // the camera's tick: mid-exposure up to the stamp error
  std::uint32_t seq = 0;
  int width_px = 0;
  int height_px = 0;            // row-major, stride == width_px
  double exposure_s = 0.0;
  const std::uint8_t* left = nullptr;
  const std::uint8_t* right = nullptr;
};

}  // namespace edgeflight::sim
