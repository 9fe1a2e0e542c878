#include "edgeflight/baselines/optical_flow.hpp"

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>
#include <vector>

namespace edgeflight::baselines {

namespace {
// OpenCV takes non-const data for Mat headers; nothing is written through them.
cv::Mat gray(const std::uint8_t* p, int width, int height) {
  return cv::Mat(height, width, CV_8UC1, const_cast<std::uint8_t*>(p));
}
}  // namespace

struct LucasKanade::Buffers {
  std::vector<cv::Point2f> corners, next;
  std::vector<unsigned char> status;
  std::vector<float> err;
};

LucasKanade::LucasKanade(const LkParams& params) : params_(params), buf_(std::make_unique<Buffers>()) {}
LucasKanade::~LucasKanade() = default;

MeanFlow LucasKanade::track(const std::uint8_t* prev, const std::uint8_t* cur, int width, int height) {
  MeanFlow out;
  const cv::Mat a = gray(prev, width, height);
  const cv::Mat b = gray(cur, width, height);
  Buffers& w = *buf_;
  cv::goodFeaturesToTrack(a, w.corners, params_.max_corners, params_.quality_level, params_.min_distance_px);
  w.status.clear();
  if (!w.corners.empty()) {
    cv::calcOpticalFlowPyrLK(a, b, w.corners, w.next, w.status, w.err, cv::Size(params_.window_px, params_.window_px),
                             params_.max_level);
  }
  double sx = 0.0, sy = 0.0;
  for (std::size_t i = 0; i < w.status.size(); ++i) {
    if (w.status[i] == 0) continue;
    sx += w.next[i].x - w.corners[i].x;
    sy += w.next[i].y - w.corners[i].y;
    ++out.tracked;
  }
  out.corners = static_cast<int>(w.corners.size());
  if (out.tracked > 0) {
    out.valid = true;
    out.flow_x_px = sx / out.tracked;
    out.flow_y_px = sy / out.tracked;
  }
  return out;
}

struct Dis::State {
  cv::Ptr<cv::DISOpticalFlow> dis = cv::DISOpticalFlow::create(cv::DISOpticalFlow::PRESET_ULTRAFAST);
  cv::Mat flow;
};

Dis::Dis() : state_(std::make_unique<State>()) {}
Dis::~Dis() = default;

MeanFlow Dis::calc(const std::uint8_t* prev, const std::uint8_t* cur, int width, int height) {
  MeanFlow out;
  state_->dis->calc(gray(prev, width, height), gray(cur, width, height), state_->flow);
  const cv::Scalar m = cv::mean(state_->flow);
  out.valid = true;
  out.flow_x_px = m[0];
  out.flow_y_px = m[1];
  return out;
}

}  // namespace edgeflight::baselines
