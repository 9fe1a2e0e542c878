// recording_test_pub: publishes stereo frames (best-effort or reliable), IMU samples and one
// transient-local ControllerStatus, each written with its stamp_ns as the DDS source timestamp,
// and logs every sample it sent as one JSON line {"topic", "seq", "publish_time", "value"} (value
// = the serialized sample decoded by the introspection, so the log holds exactly what went on the
// wire). recording_test builds the interop expectation of a recording from this log.
#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <thread>

#include "edgeflight/introspection/cdr.hpp"
#include "edgeflight/introspection/print.hpp"
#include "edgeflight/runtime/app.hpp"
#include "edgeflight/runtime/node.hpp"
#include "edgeflight/runtime/topics.hpp"

namespace runtime = edgeflight::runtime;
namespace msg = edgeflight::msg;
namespace intro = edgeflight::introspection;
namespace fdds = eprosima::fastdds::dds;

namespace {

struct Args {
  runtime::CommonOptions common;
  std::string log;
  int frames = 100;
  double frame_rate_hz = 50;
  int imu_per_frame = 4;
  bool reliable = true;
  double wait_match_s = 20;
  double linger_s = 1.0;
  double settle_s = 1.0;  // after the first match, for the other readers to match too
};

template <typename T>
std::string json_of(const T& sample) {
  typename runtime::MsgTraits<T>::PubSubType support;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(support.getSerializedSizeProvider(const_cast<T*>(&sample))());
  if (!support.serialize(const_cast<T*>(&sample), &payload)) return "null";
  const auto r = intro::decode_cdr(intro::builtin_registry(), support.getName(),
                                   std::span<const std::uint8_t>(payload.data, payload.length));
  return r.ok ? intro::to_json(r.value) : "null";
}

template <typename T>
bool write_stamped(runtime::Publisher<T>& pub, const T& sample, std::uint64_t stamp_ns) {
  const eprosima::fastrtps::Time_t t(static_cast<std::int32_t>(stamp_ns / 1'000'000'000ull),
                                      static_cast<std::uint32_t>(stamp_ns % 1'000'000'000ull));
  // A reliable keep-all writer refuses a sample while its history is full of unacknowledged ones
  // (a loaded machine); try again a few times before counting it as failed.
  for (int attempt = 0; attempt < 20; ++attempt) {
    if (pub.writer()->write_w_timestamp(const_cast<T*>(&sample), fdds::HANDLE_NIL, t) ==
        eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
      return true;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return false;
}

int run(const Args& a) {
  runtime::Node node(runtime::node_options(a.common, "recording_test_pub"));
  auto fq = runtime::builtin_writer_qos(runtime::QosPreset::kSensor);
  if (a.reliable) {
    fq.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
    fq.reliability().max_blocking_time = eprosima::fastrtps::Duration_t(5, 0);
    fq.history().kind = fdds::KEEP_ALL_HISTORY_QOS;
    fq.resource_limits().max_samples = 100;
  }
  auto iq = fq;
  auto& frames = node.advertise<msg::StereoFrame>(node.topic(runtime::topic::kStereoFrame), fq);
  auto& imu = node.advertise<msg::ImuSample>(node.topic(runtime::topic::kImu), iq);
  auto& state = node.advertise<msg::ControllerStatus>(node.topic(runtime::topic::kControllerStatus), runtime::QosPreset::kState);
  std::ofstream log(a.log, std::ios::trunc);
  if (!log) {
    std::fprintf(stderr, "recording_test_pub: cannot write %s\n", a.log.c_str());
    return 1;
  }
  auto note = [&](const std::string& topic, std::uint32_t seq, std::uint64_t stamp, const std::string& json) {
    log << "{\"topic\":\"" << topic << "\",\"seq\":" << seq << ",\"publish_time\":" << stamp << ",\"value\":" << json
        << "}\n";
  };

  // The transient-local state goes out first: the recorder must get it as a late joiner.
  msg::ControllerStatus st;
  st.stamp_ns(runtime::realtime_ns());
  st.seq(7);
  st.mode(msg::MODE_HOVER);
  st.flow_age_s(0.04);
  st.last_command_seq(3);
  st.v_ref_B_m_s({0.25, -0.5, 0.0});
  write_stamped(state, st, st.stamp_ns());
  note(state.topic_name(), st.seq(), st.stamp_ns(), json_of(st));

  const std::uint64_t start = runtime::monotonic_ns();
  while ((frames.matched() == 0 || imu.matched() == 0) &&
         runtime::monotonic_ns() - start < static_cast<std::uint64_t>(a.wait_match_s * 1e9)) {
    if (node.executor().spin_for(10'000'000) != 0 || node.executor().stopping()) return 0;
  }
  if (frames.matched() == 0 || imu.matched() == 0) {
    std::fprintf(stderr, "recording_test_pub: no subscriber matched\n");
    return 1;
  }
  node.executor().spin_for(static_cast<std::uint64_t>(a.settle_s * 1e9));

  msg::StereoFrame f;
  f.width_px(128);
  f.height_px(96);
  f.source("test");
  f.exposure_s(0.002f);
  msg::ImuSample s;
  std::uint32_t seq = 0, imu_seq = 0, failed = 0;
  node.executor().add_timer(static_cast<std::uint64_t>(1e9 / a.frame_rate_hz), [&] {
    if (seq >= static_cast<std::uint32_t>(a.frames)) {
      node.request_stop();
      return;
    }
    for (int k = 0; k < a.imu_per_frame; ++k) {
      s.stamp_ns(runtime::realtime_ns());
      s.seq(imu_seq);
      s.gyro_rad_s({0.01 * imu_seq, -0.5, std::ldexp(1.0, -30) * imu_seq});
      s.accel_m_s2({0.1f, 0.2, 9.81});
      s.accel_valid(imu_seq % 2 == 0);
      if (write_stamped(imu, s, s.stamp_ns())) note(imu.topic_name(), imu_seq, s.stamp_ns(), json_of(s));
      else ++failed;
      ++imu_seq;
    }
    f.seq(seq);
    f.stamp_ns(runtime::realtime_ns());
    std::uint32_t x = seq * 2654435761u + 1;
    f.left().resize(128 * 96);
    f.right().resize(128 * 96);
    for (std::size_t i = 0; i < f.left().size(); ++i) {
      x ^= x << 13;
      x ^= x >> 17;
      x ^= x << 5;
      f.left()[i] = static_cast<std::uint8_t>(x >> 24);
      f.right()[i] = static_cast<std::uint8_t>(x >> 16);
    }
    if (write_stamped(frames, f, f.stamp_ns())) note(frames.topic_name(), seq, f.stamp_ns(), json_of(f));
    else ++failed;
    ++seq;
  });
  node.spin();
  log.flush();
  if (a.reliable) {
    frames.writer()->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(10, 0));
    imu.writer()->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(10, 0));
  }
  node.executor().spin_for(static_cast<std::uint64_t>(a.linger_s * 1e9));
  std::printf("sent frames=%u imu=%u state=1 failed=%u\n", seq, imu_seq, failed);
  std::fflush(stdout);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"recording_test_pub: logged publisher for the recording tests"};
  auto a = std::make_shared<Args>();
  runtime::add_common_options(app, a->common, false);
  app.add_option("--log", a->log)->required();
  app.add_option("--frames", a->frames);
  app.add_option("--rate", a->frame_rate_hz)->check(CLI::Range(1.0, 2000.0));
  app.add_option("--imu-per-frame", a->imu_per_frame);
  app.add_option("--reliable", a->reliable);
  app.add_option("--wait-match", a->wait_match_s);
  app.add_option("--linger", a->linger_s);
  app.add_option("--settle", a->settle_s);
  return runtime::run_main("recording_test_pub", argc, argv, app, a->common, [&] { return run(*a); });
}
