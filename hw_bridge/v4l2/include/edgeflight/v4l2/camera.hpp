#pragma once
// A Video4Linux2 capture device with memory-mapped streaming.
//
//   V4l2Camera cam;
//   V4l2Status st = cam.open(config);            // open, QUERYCAP, S_FMT, REQBUFS, mmap, STREAMON
//   if (!st.ok()) { log(st.message); return; }
//   CapturedFrame f;
//   while (running) {
//     st = cam.wait_frame(100, f);                // select() with timeout, then DQBUF
//     if (st.code == V4l2Error::kTimeout) continue;
//     if (!st.ok()) break;
//     converter.convert(f.data, f.bytes_used, f.bytes_per_line, left, right);
//   }                                             // the frame is re-queued by the next wait_frame
//   cam.close();                                  // or the destructor: STREAMOFF, munmap, close
//
// Errors come back as a code plus a sentence naming the device and the cause; nothing throws.
// The frame stamp is the driver's (normally CLOCK_MONOTONIC at the start of exposure or end of
// readout, see `timestamp_monotonic`); this class reads no clock itself.

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "edgeflight/v4l2/convert.hpp"

#include "edgeflight/config/param.hpp"

namespace edgeflight::v4l2 {

enum class V4l2Error : std::uint8_t {
  kNone,
  kInvalidConfig,      // V4l2Config::validate() failed
  kNoDevice,           // ENOENT / ENODEV / ENXIO: no such device (or unplugged)
  kBusy,               // EBUSY: another process is using it
  kPermission,         // EACCES / EPERM
  kNotV4l2,            // the file is not a V4L2 device (VIDIOC_QUERYCAP fails with ENOTTY)
  kNotCaptureDevice,   // no V4L2_CAP_VIDEO_CAPTURE
  kNoStreaming,        // no V4L2_CAP_STREAMING (memory-mapped I/O)
  kUnsupportedFormat,  // the driver does not offer the requested pixel format
  kTimeout,            // no frame within the timeout (not fatal)
  kNotOpen,
  kIo,                 // any other system-call failure
};

struct V4l2Status {
  V4l2Error code = V4l2Error::kNone;
  std::string message;  // empty when ok
  bool ok() const { return code == V4l2Error::kNone; }
};

struct V4l2Config {
  std::string device = "/dev/video0";
  int width_px = 640;              // requested; the driver may adjust (see V4l2Camera::width_px())
  int height_px = 480;
  // Requested formats in order of preference; the first the driver accepts is used.
  std::vector<PixelFormat> formats{PixelFormat::kGrey, PixelFormat::kYuyv};
  int buffer_count = 4;            // mmap buffers requested (the driver may grant more or fewer)
  double frame_rate_hz = 0.0;      // 0 = leave the driver's rate

  template <class V>
  void visit(V& v) {
    v.check("device", device, !device.empty(), "a device path such as /dev/video0");
    v("width_px", width_px, {.unit = "px", .min = 1, .max = 8192, .doc = "width requested from the driver"});
    v("height_px", height_px, {.unit = "px", .min = 1, .max = 8192, .doc = "height requested from the driver"});
    v.check("formats", formats.size(), !formats.empty(), "at least one of GREY, YUYV");
    v("buffer_count", buffer_count, {.min = 2, .max = 32, .doc = "mmap buffers requested"});
    v("frame_rate_hz", frame_rate_hz, {.unit = "Hz", .min = 0.0, .max = 1000.0, .doc = "frame rate requested (0 = the driver's)"});
  }
  void validate() const { config::validate(*this, "v4l2"); }  // ConfigError naming the key, value and range
};

struct CapturedFrame {
  const std::uint8_t* data = nullptr;  // mapped driver memory; valid until the next wait_frame/close
  std::size_t bytes_used = 0;
  int width_px = 0;
  int height_px = 0;
  int bytes_per_line = 0;
  PixelFormat format = PixelFormat::kGrey;
  std::uint64_t stamp_ns = 0;          // driver timestamp
  bool timestamp_monotonic = false;    // V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC
  std::uint32_t sequence = 0;          // driver frame counter (gaps = frames dropped by the driver)
  bool error_flag = false;             // V4L2_BUF_FLAG_ERROR: the data may be corrupt
};

class V4l2Camera {
 public:
  V4l2Camera() = default;
  ~V4l2Camera();
  V4l2Camera(const V4l2Camera&) = delete;
  V4l2Camera& operator=(const V4l2Camera&) = delete;

  V4l2Status open(const V4l2Config& config);
  // Waits up to timeout_ms for the next frame (re-queueing the previous one first).
  V4l2Status wait_frame(int timeout_ms, CapturedFrame& frame);
  void close();

  bool is_open() const { return fd_ >= 0; }
  int width_px() const { return width_; }
  int height_px() const { return height_; }
  int bytes_per_line() const { return bytes_per_line_; }
  PixelFormat format() const { return format_; }
  const std::string& driver() const { return driver_; }
  const std::string& card() const { return card_; }
  std::size_t buffer_count() const { return buffers_.size(); }

 private:
  struct Buffer {
    void* start = nullptr;
    std::size_t length = 0;
  };
  V4l2Status fail(V4l2Error code, const std::string& what, int err);
  V4l2Status set_format(const V4l2Config& config);
  V4l2Status map_buffers(int count);
  std::string supported_formats();

  int fd_ = -1;
  std::string device_;
  std::string driver_;
  std::string card_;
  int width_ = 0;
  int height_ = 0;
  int bytes_per_line_ = 0;
  PixelFormat format_ = PixelFormat::kGrey;
  std::vector<Buffer> buffers_;
  int dequeued_ = -1;  // index of the buffer held by the caller, -1 = none
  bool streaming_ = false;
};

const char* to_string(V4l2Error code);

}  // namespace edgeflight::v4l2
