// De-rotation geometry: R_BC matches the simulator's mounting, and the rotational flow the model
// predicts equals what a pure rotation does to a pinhole image of the ground (line-fit intercept
// of the displacement field, the quantity EdgeFlow measures).
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "edgeflight/geometry/camera_model.hpp"
#include "edgeflight/testsupport/expect_invalid.hpp"

namespace ctl = edgeflight::geometry;
using Eigen::Matrix3d;
using Eigen::Vector3d;

namespace {

TEST(CameraModel, DefaultMountingLooksDownWithImageTopForward) {
  const ctl::CameraModel cam(ctl::CameraConfig{});
  const Matrix3d& R = cam.R_BC();
  EXPECT_TRUE((R * Vector3d::UnitX()).isApprox(Vector3d::UnitY(), 1e-12));   // image x = body right
  EXPECT_TRUE((R * Vector3d::UnitY()).isApprox(-Vector3d::UnitX(), 1e-12));  // image y = body backward
  EXPECT_TRUE((R * Vector3d::UnitZ()).isApprox(Vector3d::UnitZ(), 1e-12));   // optical axis = body down
}

// Pinhole with the simulator's intrinsics; body level at height h over the plane z_W = 0 (NED),
// then rotated by dtheta_B. Returns the line-fit intercept (at the image centre) of the content
// displacement along the centre row (x) or column (y).
double measured_rotational_flow(const ctl::CameraModel& cam, const Vector3d& dtheta_B, bool x_axis) {
  const auto& c = cam.config();
  const double fx = (c.width_px / 2.0) / std::tan(c.fov_x_rad / 2.0);
  const double fy = (c.height_px / 2.0) / std::tan(c.fov_y_rad / 2.0);
  const double cx = (c.width_px - 1) / 2.0, cy = (c.height_px - 1) / 2.0;
  const double h = 1.0;
  const Vector3d p_WC(0, 0, -h);
  const Matrix3d R_WC0 = cam.R_BC();
  const double angle = dtheta_B.norm();
  const Matrix3d R_WB1 = angle > 0 ? Eigen::AngleAxisd(angle, dtheta_B / angle).toRotationMatrix() : Matrix3d::Identity();
  const Matrix3d R_WC1 = R_WB1 * cam.R_BC();
  const int n = x_axis ? c.width_px : c.height_px;
  double su = 0, sd = 0, suu = 0, sud = 0;
  for (int i = 0; i < n; ++i) {
    const double u = x_axis ? i : cx, v = x_axis ? cy : i;
    const Vector3d ray_C((u - cx) / fx, (v - cy) / fy, 1.0);
    const Vector3d ray_W = R_WC0 * ray_C;
    const Vector3d P_W = p_WC + ray_W * (h / ray_W.z());  // ground hit
    const Vector3d P_C1 = R_WC1.transpose() * (P_W - p_WC);
    const double u1 = cx + fx * P_C1.x() / P_C1.z(), v1 = cy + fy * P_C1.y() / P_C1.z();
    const double pos = (x_axis ? u : v) - (x_axis ? cx : cy);
    const double d = x_axis ? u1 - u : v1 - v;
    su += pos; sd += d; suu += pos * pos; sud += pos * d;
  }
  const double slope = (n * sud - su * sd) / (n * suu - su * su);
  return (sd - slope * su) / n;
}

TEST(CameraModel, RotationalFlowMatchesPinholeGeometry) {
  const ctl::CameraModel cam(ctl::CameraConfig{});
  const double a = 0.02;  // ~1.1 deg between frames (50 deg/s at 25 Hz)
  for (const Vector3d& dtheta : {Vector3d(a, 0, 0), Vector3d(-a, 0, 0), Vector3d(0, a, 0), Vector3d(0, -a, 0),
                                 Vector3d(a, -0.5 * a, 0), Vector3d(0.3 * a, 0.7 * a, 0.02)}) {
    const Eigen::Vector2d predicted = cam.rotational_flow_px(dtheta);
    const double mx = measured_rotational_flow(cam, dtheta, true);
    const double my = measured_rotational_flow(cam, dtheta, false);
    // Within 2 % of the largest component plus the yaw cross-talk at 0.02 rad (rotation about the
    // optical axis leaves the centre fixed; its field averages to zero along a centred line).
    const double tol = 0.02 * std::max(std::abs(mx), std::abs(my)) + 0.02;
    EXPECT_NEAR(predicted.x(), mx, tol) << dtheta.transpose();
    EXPECT_NEAR(predicted.y(), my, tol) << dtheta.transpose();
  }
}

TEST(CameraModel, DefaultMountingSigns) {
  const ctl::CameraModel cam(ctl::CameraConfig{});
  // Roll right: the view swings left, content moves toward image +x (body right).
  EXPECT_GT(cam.rotational_flow_px(Vector3d(0.01, 0, 0)).x(), 0.0);
  EXPECT_NEAR(cam.rotational_flow_px(Vector3d(0.01, 0, 0)).y(), 0.0, 1e-12);
  // Pitch up: the view swings forward, content moves toward image +y (body backward).
  EXPECT_GT(cam.rotational_flow_px(Vector3d(0, 0.01, 0)).y(), 0.0);
  EXPECT_NEAR(cam.rotational_flow_px(Vector3d(0, 0.01, 0)).x(), 0.0, 1e-12);
  EXPECT_NEAR(cam.rotational_flow_px(Vector3d(0, 0.01, 0)).y(), 0.01 * 96 / cam.config().fov_y_rad, 1e-9);
}

TEST(CameraModel, LeverArmRemovesRotationInducedCameraVelocity) {
  ctl::CameraConfig c;
  c.lever_x_m = 0.05;  // camera 5 cm ahead of the body origin
  const ctl::CameraModel cam(c);
  const Vector3d w_B(0, 0, 2.0);  // yawing right: the camera moves right at 0.1 m/s
  const Vector3d v_cam_C = cam.R_BC().transpose() * Vector3d(0, 0.1, 0);
  EXPECT_TRUE(cam.camera_to_body_velocity(v_cam_C, w_B).isZero(1e-12));
}

TEST(CameraModel, ConfigValidationNamesTheKey) {
  ctl::CameraConfig c;
  c.fov_x_rad = NAN;
  EXPECT_THROW(c.validate(), std::invalid_argument);
  c = ctl::CameraConfig{};
  c.width_px = 2;
  expect_invalid_naming([&] { c.validate(); }, "width_px: value 2 outside allowed range [8, 4096]");
}

}  // namespace

TEST(Velocity, CameraVelocityHasTheOppositeSignOfContentFlow) {
  const double fov = 57.4 * M_PI / 180.0;
  const double v = ctl::velocity_from_flow(2.0, 1.3, fov, 128, 0.04);
  EXPECT_NEAR(v, -1.3 * std::tan(2.0 * fov / 128) / 0.04, 1e-12);
  EXPECT_LT(v, 0.0);
  EXPECT_GT(ctl::velocity_from_flow(-2.0, 1.3, fov, 128, 0.04), 0.0);
  EXPECT_EQ(ctl::velocity_from_flow(2.0, 1.3, fov, 128, 0.0), 0.0);
  EXPECT_EQ(ctl::velocity_from_flow(2.0, NAN, fov, 128, 0.04), 0.0);
  EXPECT_EQ(ctl::velocity_from_flow(2.0, 1.3, fov, 0, 0.04), 0.0);
}
