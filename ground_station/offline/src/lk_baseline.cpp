#include "edgeflight/offline/lk_baseline.hpp"

#ifdef EF_HAVE_OPENCV
#include <chrono>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>
#include <vector>

namespace edgeflight::offline {

LkFlow lk_flow(const std::uint8_t* prev, const std::uint8_t* cur, int width, int height, const LkParams& p) {
  LkFlow out;
  // OpenCV takes non-const data for Mat headers; nothing is written through them.
  const cv::Mat a(height, width, CV_8UC1, const_cast<std::uint8_t*>(prev));
  const cv::Mat b(height, width, CV_8UC1, const_cast<std::uint8_t*>(cur));
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<cv::Point2f> corners, next;
  cv::goodFeaturesToTrack(a, corners, p.max_corners, p.quality_level, p.min_distance_px);
  std::vector<unsigned char> status;
  std::vector<float> err;
  if (!corners.empty()) {
    cv::calcOpticalFlowPyrLK(a, b, corners, next, status, err, cv::Size(p.window_px, p.window_px), p.max_level);
  }
  double sx = 0.0, sy = 0.0;
  for (std::size_t i = 0; i < status.size(); ++i) {
    if (status[i] == 0) continue;
    sx += next[i].x - corners[i].x;
    sy += next[i].y - corners[i].y;
    ++out.tracked;
  }
  const auto t1 = std::chrono::steady_clock::now();
  out.compute_us = std::chrono::duration<double, std::micro>(t1 - t0).count();
  out.corners = static_cast<int>(corners.size());
  if (out.tracked > 0) {
    out.valid = true;
    out.flow_x_px = sx / out.tracked;
    out.flow_y_px = sy / out.tracked;
  }
  return out;
}

}  // namespace edgeflight::offline
#else
namespace edgeflight::offline {
LkFlow lk_flow(const std::uint8_t*, const std::uint8_t*, int, int, const LkParams&) { return {}; }
}  // namespace edgeflight::offline
#endif
