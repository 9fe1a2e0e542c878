#pragma once
// The OpenCV optical-flow baselines EdgeFlow is compared with: the paper's Lucas-Kanade
// (Shi-Tomasi corners on the previous frame + single-level pyramidal LK) and DIS (ultrafast
// preset). Only built with OpenCV (target ef_baselines, which defines EF_HAVE_BASELINES for its
// users); no service links it. Both keep their buffers between calls, so a loop over frames
// allocates only while the first pairs are processed.
#include <cstdint>
#include <memory>

namespace edgeflight::baselines {

// OpenCV's usual defaults, not tuned here.
struct LkParams {
  int max_corners = 100;
  double quality_level = 0.01;
  double min_distance_px = 5.0;
  int window_px = 21;
  int max_level = 0;  // single pyramid level, as in the paper
};

// Mean displacement [px] from the previous to the current image (content motion).
struct MeanFlow {
  bool valid = false;
  double flow_x_px = 0.0, flow_y_px = 0.0;
  int corners = 0, tracked = 0;  // Lucas-Kanade only: corners found / tracked
};

// Images: 8-bit gray, row-major, stride == width, both width x height.
class LucasKanade {
 public:
  explicit LucasKanade(const LkParams& params = {});
  ~LucasKanade();
  LucasKanade(const LucasKanade&) = delete;
  LucasKanade& operator=(const LucasKanade&) = delete;

  MeanFlow track(const std::uint8_t* prev, const std::uint8_t* cur, int width, int height);

 private:
  struct Buffers;
  LkParams params_;
  std::unique_ptr<Buffers> buf_;
};

class Dis {
 public:
  Dis();  // cv::DISOpticalFlow, PRESET_ULTRAFAST
  ~Dis();
  Dis(const Dis&) = delete;
  Dis& operator=(const Dis&) = delete;

  // Dense flow, reduced to its mean over the image.
  MeanFlow calc(const std::uint8_t* prev, const std::uint8_t* cur, int width, int height);

 private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace edgeflight::baselines
