#include "edgeflight/sim/renderer.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <stdexcept>

#include <Eigen/Geometry>

namespace edgeflight::sim {
namespace {

constexpr int kNoiseTableBits = 14;
constexpr std::uint32_t kNoiseTableMask = (1u << kNoiseTableBits) - 1u;
// Rays this close to the horizon (z component of the z_C = 1 ray in W) count as sky: they hit
// the plane so far away that the texture has averaged out and the intersection loses precision.
constexpr float kMinRayDown = 1e-3f;

// log2 for the mip level: exponent plus a quadratic fit of the mantissa (error < 0.01 level),
// much cheaper than std::log2 and the same on every platform.
inline float min_f(float a, float b) { return b < a ? b : a; }  // branch-free: vectorises
inline float max_f(float a, float b) { return a < b ? b : a; }

inline float fast_log2(float x) {
  const auto bits = std::bit_cast<std::uint32_t>(x);
  const auto exponent = static_cast<float>(static_cast<int>(bits >> 23u) - 127);
  const float m = std::bit_cast<float>((bits & 0x007fffffu) | 0x3f800000u) - 1.0f;
  return exponent + m * (1.3465557f - 0.3465557f * m);
}

}  // namespace

Eigen::Matrix3d rotation_from_rpy(const Eigen::Vector3d& rpy_rad) {
  return (Eigen::AngleAxisd(rpy_rad.z(), Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(rpy_rad.y(), Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(rpy_rad.x(), Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

StereoRenderer::StereoRenderer(const CameraConfig& config, std::shared_ptr<const Texture> texture,
                               std::uint64_t noise_seed)
    : config_(config),
      texture_(std::move(texture)),
      noise_rng_(noise_seed, 0xca3e7au),
      frame_gain_(config, noise_seed),
      frame_blur_(config.width_px, config.height_px),
      distortion_(config, 0.5 * config.width_px / std::tan(0.5 * config.fov_x_rad),
                  0.5 * config.height_px / std::tan(0.5 * config.fov_y_rad), 0.5 * (config.width_px - 1),
                  0.5 * (config.height_px - 1)) {
  config_.validate();
  if (!texture_) {
    throw std::invalid_argument("StereoRenderer: texture is null");
  }
  width_ = config_.width_px;
  height_ = config_.height_px;
  fx_ = 0.5 * width_ / std::tan(0.5 * config_.fov_x_rad);
  fy_ = 0.5 * height_ / std::tan(0.5 * config_.fov_y_rad);
  cx_ = 0.5 * (width_ - 1);
  cy_ = 0.5 * (height_ - 1);
  R_BC_ = rotation_from_rpy(Eigen::Vector3d(config_.mount_rpy_rad[0], config_.mount_rpy_rad[1], config_.mount_rpy_rad[2]));

  const std::size_t n = static_cast<std::size_t>(width_) * static_cast<std::size_t>(height_);
  vignette_gain_.resize(n);
  const double r2_corner = cx_ * cx_ / (fx_ * fx_) + cy_ * cy_ / (fy_ * fy_);
  for (int v = 0; v < height_; ++v) {
    for (int u = 0; u < width_; ++u) {
      const double x = (u - cx_) / fx_;
      const double y = (v - cy_) / fy_;
      const double r2 = (x * x + y * y) / r2_corner;
      vignette_gain_[static_cast<std::size_t>(v) * static_cast<std::size_t>(width_) + static_cast<std::size_t>(u)] =
          static_cast<float>(config_.gain * (1.0 - config_.vignetting * r2));
    }
  }
  accum_left_.assign(n, 0.0f);
  accum_right_.assign(n, 0.0f);
  if (distortion_.active()) distorted_.assign(n, 0.0f);
  // Box-Muller once here; per pixel only a table lookup, which is what makes noise affordable.
  GaussianRng gauss(noise_seed, 0x9a55u);
  noise_table_.resize(std::size_t{1} << kNoiseTableBits);
  for (float& g : noise_table_) {
    g = static_cast<float>(gauss.next());
  }
}

CameraPose StereoRenderer::camera_pose(const BodyPose& pose, double side) const {
  const Eigen::Matrix3d R_WB = rotation_from_rpy(pose.rpy_rad);
  CameraPose T_WC;
  T_WC.R_WC = R_WB * R_BC_;
  const Eigen::Vector3d p_BCam = Eigen::Vector3d(config_.p_BC_m[0], config_.p_BC_m[1], config_.p_BC_m[2]) +
                                 R_BC_ * Eigen::Vector3d(side * config_.baseline_m, 0.0, 0.0);
  T_WC.p_WC_m = pose.p_WB_m + R_WB * p_BCam;
  return T_WC;
}

bool StereoRenderer::project(const CameraPose& T_WC, const Eigen::Vector3d& p_W_m, double& u_px, double& v_px) const {
  const Eigen::Vector3d p_C = T_WC.R_WC.transpose() * (p_W_m - T_WC.p_WC_m);
  if (!(p_C.z() > 1e-9)) {
    return false;
  }
  u_px = cx_ + fx_ * p_C.x() / p_C.z();
  v_px = cy_ + fy_ * p_C.y() / p_C.z();
  return true;
}

void StereoRenderer::accumulate_radiance(const CameraPose& T_WC, float weight, float* accum, double cx_shift_px) const {
  const Texture& tex = *texture_;
  const auto sky = static_cast<float>(weight * config_.sky_dn);
  const double h = -T_WC.p_WC_m.z();  // optical centre above the plane z_W = 0
  const std::size_t n = static_cast<std::size_t>(width_) * static_cast<std::size_t>(height_);
  if (!(h > 0.0)) {
    for (std::size_t i = 0; i < n; ++i) {
      accum[i] += sky;
    }
    return;
  }
  // Ray of pixel (u, v) in W, scaled to z_C = 1 and with x, y in level-0 texels:
  // d(u, v) = c + u a + v b, linear in the pixel indices, so per pixel it is two multiply-adds.
  const double sx = 1.0 / tex.metres_per_texel_x();
  const double sy = 1.0 / tex.metres_per_texel_y();
  const Eigen::Vector3d a = T_WC.R_WC.col(0) / fx_;
  const Eigen::Vector3d b = T_WC.R_WC.col(1) / fy_;
  const Eigen::Vector3d c = T_WC.R_WC.col(2) - (cx_ + cx_shift_px) * a - cy_ * b;
  const auto as = static_cast<float>(a.x() * sx), at = static_cast<float>(a.y() * sy), az = static_cast<float>(a.z());
  const auto bs = static_cast<float>(b.x() * sx), bt = static_cast<float>(b.y() * sy), bz = static_cast<float>(b.z());
  const auto cs = static_cast<float>(c.x() * sx), ct = static_cast<float>(c.y() * sy), cz = static_cast<float>(c.z());
  // The texture is periodic: reduce the origin to one tile so floats keep sub-texel precision.
  const double w0 = tex.level(0).width;
  const double h0 = tex.level(0).height;
  double os_d = T_WC.p_WC_m.x() * sx;
  double ot_d = T_WC.p_WC_m.y() * sy;
  os_d -= std::floor(os_d / w0) * w0;
  ot_d -= std::floor(ot_d / h0) * h0;
  const auto os = static_cast<float>(os_d);
  const auto ot = static_cast<float>(ot_d);
  const auto hf = static_cast<float>(h);

  // Two passes per row: the geometry (ray, plane hit, footprint, mip level) is branch-free
  // and vectorises; the texture fetches that follow are scalar but use integer coordinates.
  constexpr int kMaxWidth = 640;
  alignas(16) float lod_row[kMaxWidth];
  alignas(16) int s_row[kMaxWidth];
  alignas(16) int t_row[kMaxWidth];
  constexpr auto fixed_one = static_cast<float>(1 << Texture::kFixedBits);
  // Keeps fixed-point coordinates inside int range whatever the height; only rays so far away
  // that they sample the coarsest levels can reach the limit.
  constexpr float kCoordLimit = 4.0e6f;
  const auto top_lod = static_cast<float>(tex.levels() - 1);
  for (int v = 0; v < height_; ++v) {
    const float fv = static_cast<float>(v);
    const float row_s = cs + fv * bs;
    const float row_t = ct + fv * bt;
    const float row_z = cz + fv * bz;
    for (int u = 0; u < width_; ++u) {
      const float fu = static_cast<float>(u);
      const float dz_raw = row_z + fu * az;
      const float dz = max_f(dz_raw, kMinRayDown);
      const float inv = 1.0f / dz;
      const float rs = (row_s + fu * as) * inv;
      const float rt = (row_t + fu * at) * inv;
      const float s = min_f(max_f(os + hf * rs, -kCoordLimit), kCoordLimit);
      const float t = min_f(max_f(ot + hf * rt, -kCoordLimit), kCoordLimit);
      // Footprint: derivatives of the hit point (texels) with respect to the pixel indices.
      const float q = hf * inv;
      const float su = q * (as - rs * az), tu = q * (at - rt * az);
      const float sv = q * (bs - rs * bz), tv = q * (bt - rt * bz);
      const float fp2 = max_f(su * su + tu * tu, sv * sv + tv * tv);
      const float lod = min_f(max_f(0.5f * fast_log2(fp2), 0.0f), top_lod);
      lod_row[u] = dz_raw > kMinRayDown ? lod : -1.0f;  // -1 marks sky
      s_row[u] = static_cast<int>(s * fixed_one);
      t_row[u] = static_cast<int>(t * fixed_one);
    }
    float* out = accum + static_cast<std::ptrdiff_t>(v) * width_;
    for (int u = 0; u < width_; ++u) {
      const float lod = lod_row[u];
      out[u] += lod < 0.0f ? sky : weight * tex.sample_trilinear_fixed(s_row[u], t_row[u], lod);
    }
  }
}

void StereoRenderer::finish(const float* accum, std::uint8_t* out, float frame_gain) {
  const std::size_t n = static_cast<std::size_t>(width_) * static_cast<std::size_t>(height_);
  if (distortion_.active()) {
    distortion_.apply(accum, distorted_.data());
    accum = distorted_.data();
  }
  const auto sigma = static_cast<float>(config_.read_noise_std_dn);
  const float* table = noise_table_.data();
  for (std::size_t i = 0; i < n; i += 2) {
    const std::uint32_t r = noise_rng_.next_u32();
    const float n0 = sigma * table[r & kNoiseTableMask];
    const float n1 = sigma * table[(r >> 16u) & kNoiseTableMask];
    for (std::size_t k = 0; k < 2 && i + k < n; ++k) {
      const float radiance = frame_gain == 1.0f ? accum[i + k] : accum[i + k] * frame_gain;
      const float value = radiance * vignette_gain_[i + k] + (k == 0 ? n0 : n1) + 0.5f;
      out[i + k] = value <= 0.0f ? std::uint8_t{0} : value >= 255.0f ? std::uint8_t{255} : static_cast<std::uint8_t>(value);
    }
  }
}

bool StereoRenderer::centre_motion_px(const BodyPose& from, const BodyPose& to, double& du_px, double& dv_px) const {
  du_px = dv_px = 0.0;
  const CameraPose a = left_camera_pose(from);
  const Eigen::Vector3d ray = a.R_WC.col(2);  // the principal ray
  if (!(ray.z() > 1e-6) || !(a.p_WC_m.z() < 0.0)) return false;
  const Eigen::Vector3d ground = a.p_WC_m + ray * (-a.p_WC_m.z() / ray.z());
  double u = 0.0, v = 0.0;
  if (!project(left_camera_pose(to), ground, u, v)) return false;
  du_px = u - cx_;
  dv_px = v - cy_;
  return true;
}

bool StereoRenderer::render(std::span<const BodyPose> sub_exposure_poses, std::uint8_t* left, std::uint8_t* right,
                            std::uint64_t stamp_ns, const BlurSpan* blur) {
  if (left == nullptr || right == nullptr || sub_exposure_poses.empty()) {
    return false;
  }
  std::fill(accum_left_.begin(), accum_left_.end(), 0.0f);
  std::fill(accum_right_.begin(), accum_right_.end(), 0.0f);
  const float weight = 1.0f / static_cast<float>(sub_exposure_poses.size());
  for (const BodyPose& pose : sub_exposure_poses) {
    accumulate_radiance(left_camera_pose(pose), weight, accum_left_.data());
    accumulate_radiance(right_camera_pose(pose), weight, accum_right_.data(), -config_.right_disparity_offset_px);
  }
  double du = 0.0, dv = 0.0;
  if (blur != nullptr && centre_motion_px(blur->from, blur->to, du, dv)) {
    frame_blur_.set(1.0 + std::abs(du), 1.0 + std::abs(dv));
    frame_blur_.apply(accum_left_.data());
    frame_blur_.apply(accum_right_.data());
  }
  const float gain = frame_gain_.next(stamp_ns);
  finish(accum_left_.data(), left, gain);
  finish(accum_right_.data(), right, gain);
  return true;
}

}  // namespace edgeflight::sim
