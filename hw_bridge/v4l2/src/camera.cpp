#include "edgeflight/v4l2/camera.hpp"

#include <fcntl.h>
#include <linux/videodev2.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <sys/select.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <stdexcept>

namespace edgeflight::v4l2 {
namespace {

int xioctl(int fd, unsigned long request, void* arg) {
  int r;
  do {
    r = ::ioctl(fd, request, arg);
  } while (r == -1 && errno == EINTR);
  return r;
}

std::uint32_t fourcc(PixelFormat f) { return f == PixelFormat::kYuyv ? V4L2_PIX_FMT_YUYV : V4L2_PIX_FMT_GREY; }

std::string fourcc_text(std::uint32_t code) {
  std::string s(4, ' ');
  for (int i = 0; i < 4; ++i) s[static_cast<std::size_t>(i)] = static_cast<char>((code >> (8 * i)) & 0xffu);
  return s;
}

V4l2Error classify(int err) {
  switch (err) {
    case ENOENT:
    case ENODEV:
    case ENXIO: return V4l2Error::kNoDevice;
    case EBUSY: return V4l2Error::kBusy;
    case EACCES:
    case EPERM: return V4l2Error::kPermission;
    case ENOTTY: return V4l2Error::kNotV4l2;
    default: return V4l2Error::kIo;
  }
}

}  // namespace

const char* to_string(V4l2Error code) {
  switch (code) {
    case V4l2Error::kNone: return "ok";
    case V4l2Error::kInvalidConfig: return "invalid configuration";
    case V4l2Error::kNoDevice: return "no such device";
    case V4l2Error::kBusy: return "device busy";
    case V4l2Error::kPermission: return "permission denied";
    case V4l2Error::kNotV4l2: return "not a V4L2 device";
    case V4l2Error::kNotCaptureDevice: return "not a video capture device";
    case V4l2Error::kNoStreaming: return "no streaming I/O";
    case V4l2Error::kUnsupportedFormat: return "unsupported pixel format";
    case V4l2Error::kTimeout: return "timeout";
    case V4l2Error::kNotOpen: return "not open";
    case V4l2Error::kIo: return "I/O error";
  }
  return "?";
}


V4l2Camera::~V4l2Camera() { close(); }

V4l2Status V4l2Camera::fail(V4l2Error code, const std::string& what, int err) {
  std::string message = "V4L2 device " + device_ + ": " + what;
  if (err != 0) {
    message += std::string(" (") + std::strerror(err) + ")";
  }
  if (code == V4l2Error::kBusy) {
    message += "; another process is probably streaming from it";
  } else if (code == V4l2Error::kPermission) {
    message += "; is the user in the 'video' group?";
  }
  close();
  return {code, message};
}

V4l2Status V4l2Camera::open(const V4l2Config& config) {
  close();
  try {
    config.validate();
  } catch (const std::invalid_argument& e) {
    return {V4l2Error::kInvalidConfig, e.what()};
  }
  device_ = config.device;
  fd_ = ::open(device_.c_str(), O_RDWR | O_NONBLOCK | O_CLOEXEC);
  if (fd_ < 0) {
    const int err = errno;
    const V4l2Error code = classify(err);
    return fail(code, code == V4l2Error::kNoDevice ? "does not exist" : "cannot be opened", err);
  }
  struct stat st{};
  if (::fstat(fd_, &st) == 0 && !S_ISCHR(st.st_mode)) {
    return fail(V4l2Error::kNotV4l2, "is not a character device", 0);
  }
  v4l2_capability cap{};
  if (xioctl(fd_, VIDIOC_QUERYCAP, &cap) != 0) {
    const int err = errno;
    const V4l2Error code = classify(err) == V4l2Error::kIo ? V4l2Error::kNotV4l2 : classify(err);
    return fail(code, "VIDIOC_QUERYCAP failed: not a V4L2 device", err);
  }
  driver_ = reinterpret_cast<const char*>(cap.driver);
  card_ = reinterpret_cast<const char*>(cap.card);
  const std::uint32_t caps = (cap.capabilities & V4L2_CAP_DEVICE_CAPS) != 0 ? cap.device_caps : cap.capabilities;
  if ((caps & V4L2_CAP_VIDEO_CAPTURE) == 0) {
    return fail(V4l2Error::kNotCaptureDevice, "(" + card_ + ") is not a single-planar video capture device", 0);
  }
  if ((caps & V4L2_CAP_STREAMING) == 0) {
    return fail(V4l2Error::kNoStreaming, "(" + card_ + ") does not support streaming (mmap) I/O", 0);
  }
  V4l2Status s = set_format(config);
  if (!s.ok()) {
    return s;
  }
  if (config.frame_rate_hz > 0.0) {
    // Best effort: many drivers ignore or round it; the stream's own stamps are authoritative.
    v4l2_streamparm parm{};
    parm.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    parm.parm.capture.timeperframe.numerator = 1000;
    parm.parm.capture.timeperframe.denominator = static_cast<std::uint32_t>(std::lround(config.frame_rate_hz * 1000.0));
    (void)xioctl(fd_, VIDIOC_S_PARM, &parm);
  }
  s = map_buffers(config.buffer_count);
  if (!s.ok()) {
    return s;
  }
  for (std::size_t i = 0; i < buffers_.size(); ++i) {
    v4l2_buffer buf{};
    buf.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    buf.memory = V4L2_MEMORY_MMAP;
    buf.index = static_cast<std::uint32_t>(i);
    if (xioctl(fd_, VIDIOC_QBUF, &buf) != 0) {
      const int err = errno;
      return fail(classify(err), "VIDIOC_QBUF failed", err);
    }
  }
  v4l2_buf_type type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  if (xioctl(fd_, VIDIOC_STREAMON, &type) != 0) {
    const int err = errno;
    return fail(classify(err), "VIDIOC_STREAMON failed", err);
  }
  streaming_ = true;
  return {};
}

std::string V4l2Camera::supported_formats() {
  std::string list;
  for (std::uint32_t i = 0; i < 64; ++i) {
    v4l2_fmtdesc desc{};
    desc.index = i;
    desc.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    if (xioctl(fd_, VIDIOC_ENUM_FMT, &desc) != 0) break;
    list += (list.empty() ? "" : ", ") + fourcc_text(desc.pixelformat);
  }
  return list.empty() ? "none reported" : list;
}

V4l2Status V4l2Camera::set_format(const V4l2Config& config) {
  std::string tried;
  for (PixelFormat want : config.formats) {
    v4l2_format fmt{};
    fmt.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    fmt.fmt.pix.width = static_cast<std::uint32_t>(config.width_px);
    fmt.fmt.pix.height = static_cast<std::uint32_t>(config.height_px);
    fmt.fmt.pix.pixelformat = fourcc(want);
    fmt.fmt.pix.field = V4L2_FIELD_NONE;
    if (xioctl(fd_, VIDIOC_S_FMT, &fmt) != 0) {
      const int err = errno;
      if (err == EINVAL) {  // some drivers reject instead of adjusting
        tried += (tried.empty() ? "" : ", ") + std::string(to_string(want));
        continue;
      }
      return fail(classify(err), "VIDIOC_S_FMT failed", err);
    }
    if (fmt.fmt.pix.pixelformat != fourcc(want)) {  // the driver substituted its own format
      tried += (tried.empty() ? "" : ", ") + std::string(to_string(want));
      continue;
    }
    format_ = want;
    width_ = static_cast<int>(fmt.fmt.pix.width);
    height_ = static_cast<int>(fmt.fmt.pix.height);
    const int min_line = width_ * bytes_per_pixel(want);
    bytes_per_line_ = std::max(min_line, static_cast<int>(fmt.fmt.pix.bytesperline));
    return {};
  }
  const std::string offered = supported_formats();
  return fail(V4l2Error::kUnsupportedFormat, "offers none of the requested formats (" + tried + "); it offers: " + offered, 0);
}

V4l2Status V4l2Camera::map_buffers(int count) {
  v4l2_requestbuffers req{};
  req.count = static_cast<std::uint32_t>(count);
  req.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  req.memory = V4L2_MEMORY_MMAP;
  if (xioctl(fd_, VIDIOC_REQBUFS, &req) != 0) {
    const int err = errno;
    if (err == EINVAL) {
      return fail(V4l2Error::kNoStreaming, "does not support memory-mapped streaming", err);
    }
    return fail(classify(err), "VIDIOC_REQBUFS failed", err);
  }
  if (req.count < 2) {
    return fail(V4l2Error::kIo, "granted only " + std::to_string(req.count) + " buffer(s); need at least 2", 0);
  }
  buffers_.resize(req.count);
  for (std::uint32_t i = 0; i < req.count; ++i) {
    v4l2_buffer buf{};
    buf.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    buf.memory = V4L2_MEMORY_MMAP;
    buf.index = i;
    if (xioctl(fd_, VIDIOC_QUERYBUF, &buf) != 0) {
      const int err = errno;
      return fail(classify(err), "VIDIOC_QUERYBUF failed", err);
    }
    void* p = ::mmap(nullptr, buf.length, PROT_READ | PROT_WRITE, MAP_SHARED, fd_, buf.m.offset);
    if (p == MAP_FAILED) {
      const int err = errno;
      return fail(V4l2Error::kIo, "mmap of buffer " + std::to_string(i) + " failed", err);
    }
    buffers_[i].start = p;
    buffers_[i].length = buf.length;
  }
  return {};
}

V4l2Status V4l2Camera::wait_frame(int timeout_ms, CapturedFrame& frame) {
  if (fd_ < 0 || !streaming_) {
    return {V4l2Error::kNotOpen, "V4L2 device " + device_ + ": not open"};
  }
  if (dequeued_ >= 0) {
    v4l2_buffer buf{};
    buf.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    buf.memory = V4L2_MEMORY_MMAP;
    buf.index = static_cast<std::uint32_t>(dequeued_);
    dequeued_ = -1;
    if (xioctl(fd_, VIDIOC_QBUF, &buf) != 0) {
      const int err = errno;
      return fail(classify(err), "VIDIOC_QBUF failed", err);
    }
  }
  timeout_ms = std::max(0, timeout_ms);
  for (;;) {
    fd_set fds;
    FD_ZERO(&fds);
    FD_SET(fd_, &fds);
    timeval tv{};
    tv.tv_sec = timeout_ms / 1000;
    tv.tv_usec = static_cast<suseconds_t>((timeout_ms % 1000) * 1000);
    const int r = ::select(fd_ + 1, &fds, nullptr, nullptr, &tv);
    if (r < 0) {
      if (errno == EINTR) {
        // A signal (e.g. shutdown) interrupts the wait: report a timeout so the loop can check.
        return {V4l2Error::kTimeout, "V4L2 device " + device_ + ": wait interrupted"};
      }
      const int err = errno;
      return fail(V4l2Error::kIo, "select failed", err);
    }
    if (r == 0) {
      return {V4l2Error::kTimeout, "V4L2 device " + device_ + ": no frame within " + std::to_string(timeout_ms) + " ms"};
    }
    v4l2_buffer buf{};
    buf.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    buf.memory = V4L2_MEMORY_MMAP;
    if (xioctl(fd_, VIDIOC_DQBUF, &buf) != 0) {
      if (errno == EAGAIN) continue;  // readable but nothing ready yet
      const int err = errno;
      return fail(classify(err), "VIDIOC_DQBUF failed", err);
    }
    if (buf.index >= buffers_.size()) {
      return fail(V4l2Error::kIo, "driver returned buffer index " + std::to_string(buf.index) + " out of range", 0);
    }
    dequeued_ = static_cast<int>(buf.index);
    const Buffer& b = buffers_[buf.index];
    frame.data = static_cast<const std::uint8_t*>(b.start);
    frame.bytes_used = std::min<std::size_t>(buf.bytesused, b.length);
    frame.width_px = width_;
    frame.height_px = height_;
    frame.bytes_per_line = bytes_per_line_;
    frame.format = format_;
    frame.stamp_ns = static_cast<std::uint64_t>(buf.timestamp.tv_sec) * 1000000000ULL +
                     static_cast<std::uint64_t>(buf.timestamp.tv_usec) * 1000ULL;
    frame.timestamp_monotonic = (buf.flags & V4L2_BUF_FLAG_TIMESTAMP_MASK) == V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC;
    frame.sequence = buf.sequence;
    frame.error_flag = (buf.flags & V4L2_BUF_FLAG_ERROR) != 0;
    return {};
  }
}

void V4l2Camera::close() {
  if (fd_ >= 0) {
    if (streaming_) {
      v4l2_buf_type type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
      (void)xioctl(fd_, VIDIOC_STREAMOFF, &type);
    }
    for (Buffer& b : buffers_) {
      if (b.start != nullptr) ::munmap(b.start, b.length);
    }
    if (!buffers_.empty()) {
      v4l2_requestbuffers req{};  // release the driver's buffers so the next open can allocate
      req.count = 0;
      req.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
      req.memory = V4L2_MEMORY_MMAP;
      (void)xioctl(fd_, VIDIOC_REQBUFS, &req);
    }
    ::close(fd_);
  }
  fd_ = -1;
  buffers_.clear();
  dequeued_ = -1;
  streaming_ = false;
}

}  // namespace edgeflight::v4l2
