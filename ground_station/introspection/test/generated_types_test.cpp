// Every generated topic type: serialized by fastddsgen's PubSubType, decoded by the introspection
// library field by field; re-encoded by the library and read back by the generated code.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <set>

#include "AttitudeSetpointPubSubTypes.h"
#include "CommandPubSubTypes.h"
#include "ControllerStatusPubSubTypes.h"
#include "EdgeFlowResultPubSubTypes.h"
#include "GroundTruthPubSubTypes.h"
#include "HeartbeatPubSubTypes.h"
#include "NodeInfoPubSubTypes.h"
#include "ImuSamplePubSubTypes.h"
#include "StereoFramePubSubTypes.h"
#include "VelocityEstimatePubSubTypes.h"
#include "VelocityReferencePubSubTypes.h"
#include "edgeflight/introspection/cdr.hpp"
#include "edgeflight/introspection/print.hpp"

namespace ei = edgeflight::introspection;
namespace msg = edgeflight::msg;
using eprosima::fastrtps::rtps::SerializedPayload_t;

namespace {

template <class PubSub, class T>
std::vector<std::uint8_t> serialize(T& sample) {
  PubSub type;
  SerializedPayload_t payload(type.getSerializedSizeProvider(&sample)());
  EXPECT_TRUE(type.serialize(&sample, &payload));
  return std::vector<std::uint8_t>(payload.data, payload.data + payload.length);
}

template <class PubSub, class T>
bool deserialize(const std::vector<std::uint8_t>& bytes, T& out) {
  PubSub type;
  SerializedPayload_t payload(static_cast<std::uint32_t>(bytes.size()));
  std::memcpy(payload.data, bytes.data(), bytes.size());
  payload.length = static_cast<std::uint32_t>(bytes.size());
  return type.deserialize(&payload, &out);
}

const ei::Value& field(const ei::Value& v, const char* path) {
  const ei::Value* f = v.find(path);
  if (f == nullptr) {
    ADD_FAILURE() << "missing field " << path;
    static const ei::Value empty;
    return empty;
  }
  return *f;
}

void expect_u(const ei::Value& v, const char* path, std::uint64_t want) {
  const auto& f = field(v, path);
  EXPECT_EQ(f.kind, ei::Value::Kind::kUInt) << path;
  EXPECT_EQ(f.u, want) << path;
}
void expect_f(const ei::Value& v, const char* path, double want) {
  const auto& f = field(v, path);
  EXPECT_EQ(f.kind, ei::Value::Kind::kFloat) << path;
  EXPECT_EQ(f.f, want) << path;  // exact: float32 widens to double without rounding
}
void expect_b(const ei::Value& v, const char* path, bool want) {
  const auto& f = field(v, path);
  EXPECT_EQ(f.kind, ei::Value::Kind::kBool) << path;
  EXPECT_EQ(f.b, want) << path;
}
void expect_s(const ei::Value& v, const char* path, const std::string& want) {
  const auto& f = field(v, path);
  EXPECT_EQ(f.kind, ei::Value::Kind::kString) << path;
  EXPECT_EQ(f.s, want) << path;
}
void expect_e(const ei::Value& v, const char* path, const std::string& name, std::uint32_t value) {
  const auto& f = field(v, path);
  EXPECT_EQ(f.kind, ei::Value::Kind::kEnum) << path;
  EXPECT_EQ(f.s, name) << path;
  EXPECT_EQ(f.u, value) << path;
}
template <std::size_t N>
void expect_arr(const ei::Value& v, const char* path, const std::array<double, N>& want) {
  const auto& f = field(v, path);
  ASSERT_EQ(f.kind, ei::Value::Kind::kList) << path;
  ASSERT_EQ(f.items.size(), N) << path;
  for (std::size_t k = 0; k < N; ++k) {
    EXPECT_EQ(f.items[k].kind, ei::Value::Kind::kFloat);
    EXPECT_EQ(f.items[k].f, want[k]) << path << "[" << k << "]";
  }
}

// Decodes `bytes`, runs `check` on the value, then re-encodes: the bytes must be identical and
// the generated deserializer must read back a sample equal to the original.
template <class PubSub, class T, class Check>
void round_trip(const char* type_name, T& sample, Check check) {
  const auto bytes = serialize<PubSub>(sample);
  ASSERT_GE(bytes.size(), 4u);
  EXPECT_EQ(bytes[0], 0x00);
  EXPECT_EQ(bytes[1], 0x01);  // CDR_LE
  const auto& reg = ei::builtin_registry();
  const ei::DecodeResult r = ei::decode_cdr(reg, type_name, bytes);
  ASSERT_TRUE(r.ok) << r.error;
  check(r.value);

  std::vector<std::uint8_t> again;
  std::string error;
  ASSERT_TRUE(ei::encode_cdr(reg, type_name, r.value, again, error)) << error;
  EXPECT_EQ(again, bytes);
  T back;
  ASSERT_TRUE(deserialize<PubSub>(again, back));
  EXPECT_TRUE(back == sample);

  // Big-endian encoding decodes to the same value (the header says which).
  std::vector<std::uint8_t> big;
  ASSERT_TRUE(ei::encode_cdr(reg, type_name, r.value, big, error, ei::Endian::kBig)) << error;
  EXPECT_EQ(big[1], 0x00);
  const ei::DecodeResult rb = ei::decode_cdr(reg, type_name, big);
  ASSERT_TRUE(rb.ok) << rb.error;
  EXPECT_TRUE(rb.value == r.value);

  // Every strict prefix is rejected, never read past.
  const std::size_t step = bytes.size() > 4096 ? 97 : 1;
  for (std::size_t n = 0; n < r.consumed; n += step) {
    const std::vector<std::uint8_t> cut(bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(n));
    const ei::DecodeResult rc = ei::decode_cdr(reg, type_name, cut);
    EXPECT_FALSE(rc.ok) << "prefix of " << n << " bytes accepted";
  }
}

std::array<double, 3> d3(double a, double b, double c) { return {a, b, c}; }

}  // namespace

TEST(GeneratedTypes, EveryIdlStructIsCoveredHere) {
  const std::set<std::string> covered = {
      "edgeflight::msg::StereoFrame",       "edgeflight::msg::ImuSample",        "edgeflight::msg::GroundTruth",
      "edgeflight::msg::EdgeFlowResult",    "edgeflight::msg::VelocityEstimate", "edgeflight::msg::AttitudeSetpoint",
      "edgeflight::msg::ControllerStatus",  "edgeflight::msg::VelocityReference", "edgeflight::msg::Command",
      "edgeflight::msg::Heartbeat",         "edgeflight::msg::NodeInfo"};
  const auto names = ei::builtin_registry().struct_names();
  EXPECT_EQ(std::set<std::string>(names.begin(), names.end()), covered)
      << "a topic type was added or renamed: add a round-trip test for it";
}

TEST(GeneratedTypes, StereoFrame) {
  msg::StereoFrame s;
  s.stamp_ns(1'765'500'000'123'456'789ull);
  s.seq(4'000'000'001u);
  s.width_px(128);
  s.height_px(96);
  s.exposure_s(0.0042f);
  s.source("dataset");
  std::vector<std::uint8_t> left(128 * 96), right(128 * 96);
  for (std::size_t k = 0; k < left.size(); ++k) {
    left[k] = static_cast<std::uint8_t>(k * 7 + 3);
    right[k] = static_cast<std::uint8_t>(255 - k % 251);
  }
  s.left(left);
  s.right(right);
  round_trip<msg::StereoFramePubSubType>("edgeflight::msg::StereoFrame", s, [&](const ei::Value& v) {
    expect_u(v, "stamp_ns", 1'765'500'000'123'456'789ull);
    expect_u(v, "seq", 4'000'000'001u);
    expect_u(v, "width_px", 128);
    expect_u(v, "height_px", 96);
    expect_f(v, "exposure_s", static_cast<double>(0.0042f));
    expect_s(v, "source", "dataset");
    ASSERT_EQ(field(v, "left").kind, ei::Value::Kind::kBytes);
    EXPECT_EQ(field(v, "left").bytes, left);
    EXPECT_EQ(field(v, "right").bytes, right);
  });
}

TEST(GeneratedTypes, ImuSample) {
  msg::ImuSample s;
  s.stamp_ns(123456789012345ull);
  s.seq(77);
  s.gyro_rad_s({0.125, -2.5e-3, 3.75});
  s.accel_m_s2({-0.1, 0.2, -9.80665});
  s.accel_valid(true);
  s.derived(false);
  round_trip<msg::ImuSamplePubSubType>("edgeflight::msg::ImuSample", s, [&](const ei::Value& v) {
    expect_u(v, "stamp_ns", 123456789012345ull);
    expect_u(v, "seq", 77);
    expect_arr(v, "gyro_rad_s", d3(0.125, -2.5e-3, 3.75));
    expect_arr(v, "accel_m_s2", d3(-0.1, 0.2, -9.80665));
    expect_b(v, "accel_valid", true);
    expect_b(v, "derived", false);
  });
}

TEST(GeneratedTypes, GroundTruth) {
  msg::GroundTruth s;
  s.stamp_ns(9ull << 40);
  s.seq(5);
  s.p_W_m({1.5, -2.25, -0.75});
  s.v_W_m_s({0.1, 0.2, 0.3});
  s.v_B_m_s({-0.4, 0.5, -0.6});
  s.q_WB({0.7071067811865476, 0.0, 0.7071067811865476, 0.0});
  s.rpy_rad({0.01, -0.02, 3.14});
  s.w_B_rad_s({1e-9, -1e300, 4.0});
  s.height_m(0.875);
  s.velocity_valid(true);
  s.on_ground(true);
  s.touchdown_speed_m_s(1.25);
  round_trip<msg::GroundTruthPubSubType>("edgeflight::msg::GroundTruth", s, [&](const ei::Value& v) {
    expect_u(v, "stamp_ns", 9ull << 40);
    expect_u(v, "seq", 5);
    expect_arr(v, "p_W_m", d3(1.5, -2.25, -0.75));
    expect_arr(v, "v_W_m_s", d3(0.1, 0.2, 0.3));
    expect_arr(v, "v_B_m_s", d3(-0.4, 0.5, -0.6));
    expect_arr(v, "q_WB", std::array<double, 4>{0.7071067811865476, 0.0, 0.7071067811865476, 0.0});
    expect_arr(v, "rpy_rad", d3(0.01, -0.02, 3.14));
    expect_arr(v, "w_B_rad_s", d3(1e-9, -1e300, 4.0));
    expect_f(v, "height_m", 0.875);
    expect_b(v, "velocity_valid", true);
    expect_b(v, "on_ground", true);
    expect_f(v, "touchdown_speed_m_s", 1.25);
  });
}

TEST(GeneratedTypes, EdgeFlowResult) {
  msg::EdgeFlowResult s;
  s.stamp_ns(1001);
  s.seq(2002);
  s.source_stamp_ns(3003);
  s.source_seq(4004);
  s.flow_x_px(1.25f);
  s.flow_y_px(-0.3f);
  s.div_x(0.001f);
  s.div_y(-0.002f);
  s.height_m(1.1f);
  s.height_valid(true);
  s.disparity_px(7.5f);
  s.quality_x(0.9f);
  s.quality_y(0.8f);
  s.horizon_x(3);
  s.horizon_y(65535);
  s.dt_s(0.04f);
  s.search_offset_x_px(-1.5f);
  s.search_offset_y_px(2.5f);
  s.compute_us(123.4f);
  round_trip<msg::EdgeFlowResultPubSubType>("edgeflight::msg::EdgeFlowResult", s, [&](const ei::Value& v) {
    expect_u(v, "stamp_ns", 1001);
    expect_u(v, "seq", 2002);
    expect_u(v, "source_stamp_ns", 3003);
    expect_u(v, "source_seq", 4004);
    expect_f(v, "flow_x_px", 1.25f);
    expect_f(v, "flow_y_px", -0.3f);
    expect_f(v, "div_x", 0.001f);
    expect_f(v, "div_y", -0.002f);
    expect_f(v, "height_m", 1.1f);
    expect_b(v, "height_valid", true);
    expect_f(v, "disparity_px", 7.5f);
    expect_f(v, "quality_x", 0.9f);
    expect_f(v, "quality_y", 0.8f);
    expect_u(v, "horizon_x", 3);
    expect_u(v, "horizon_y", 65535);
    expect_f(v, "dt_s", 0.04f);
    expect_f(v, "search_offset_x_px", -1.5f);
    expect_f(v, "search_offset_y_px", 2.5f);
    expect_f(v, "compute_us", 123.4f);
  });
}

TEST(GeneratedTypes, VelocityEstimate) {
  msg::VelocityEstimate s;
  s.stamp_ns(11);
  s.seq(12);
  s.source_stamp_ns(13);
  s.v_B_m_s({0.11, -0.22, 0.33});
  s.v_raw_B_m_s({0.44, -0.55, 0.66});
  s.height_m(1.77);
  s.quality(0.625f);
  s.valid(true);
  round_trip<msg::VelocityEstimatePubSubType>("edgeflight::msg::VelocityEstimate", s, [&](const ei::Value& v) {
    expect_u(v, "stamp_ns", 11);
    expect_u(v, "seq", 12);
    expect_u(v, "source_stamp_ns", 13);
    expect_arr(v, "v_B_m_s", d3(0.11, -0.22, 0.33));
    expect_arr(v, "v_raw_B_m_s", d3(0.44, -0.55, 0.66));
    expect_f(v, "height_m", 1.77);
    expect_f(v, "quality", 0.625);
    expect_b(v, "valid", true);
  });
}

TEST(GeneratedTypes, AttitudeSetpoint) {
  msg::AttitudeSetpoint s;
  s.stamp_ns(21);
  s.seq(22);
  s.source_stamp_ns(23);
  s.roll_rad(-0.05);
  s.pitch_rad(0.06);
  s.yaw_rate_rad_s(-0.07);
  s.height_ref_m(1.0);
  s.armed(true);
  round_trip<msg::AttitudeSetpointPubSubType>("edgeflight::msg::AttitudeSetpoint", s, [&](const ei::Value& v) {
    expect_u(v, "stamp_ns", 21);
    expect_u(v, "seq", 22);
    expect_u(v, "source_stamp_ns", 23);
    expect_f(v, "roll_rad", -0.05);
    expect_f(v, "pitch_rad", 0.06);
    expect_f(v, "yaw_rate_rad_s", -0.07);
    expect_f(v, "height_ref_m", 1.0);
    expect_b(v, "armed", true);
  });
}

TEST(GeneratedTypes, ControllerStatus) {
  msg::ControllerStatus s;
  s.stamp_ns(31);
  s.seq(32);
  s.mode(msg::MODE_HOVER);
  s.failsafe_reason(msg::FAILSAFE_LOW_QUALITY);
  s.flow_age_s(0.04);
  s.imu_age_s(0.002);
  s.reference_age_s(0.1);
  s.last_command_seq(33);
  s.v_ref_B_m_s({0.3, -0.2, 0.0});
  round_trip<msg::ControllerStatusPubSubType>("edgeflight::msg::ControllerStatus", s, [&](const ei::Value& v) {
    expect_u(v, "stamp_ns", 31);
    expect_u(v, "seq", 32);
    expect_e(v, "mode", "MODE_HOVER", 3);
    expect_e(v, "failsafe_reason", "FAILSAFE_LOW_QUALITY", 4);
    expect_f(v, "flow_age_s", 0.04);
    expect_f(v, "imu_age_s", 0.002);
    expect_f(v, "reference_age_s", 0.1);
    expect_u(v, "last_command_seq", 33);
    expect_arr(v, "v_ref_B_m_s", d3(0.3, -0.2, 0.0));
  });
}

TEST(GeneratedTypes, VelocityReference) {
  msg::VelocityReference s;
  s.stamp_ns(41);
  s.seq(42);
  s.v_B_m_s({0.0, 0.5, 0.0});
  s.ttl_s(0.3);
  round_trip<msg::VelocityReferencePubSubType>("edgeflight::msg::VelocityReference", s, [&](const ei::Value& v) {
    expect_u(v, "stamp_ns", 41);
    expect_u(v, "seq", 42);
    expect_arr(v, "v_B_m_s", d3(0.0, 0.5, 0.0));
    expect_f(v, "ttl_s", 0.3);
  });
}

TEST(GeneratedTypes, Command) {
  msg::Command s;
  s.stamp_ns(51);
  s.seq(52);
  s.kind(msg::CMD_LAND);
  s.issuer("console@ground-1");
  round_trip<msg::CommandPubSubType>("edgeflight::msg::Command", s, [&](const ei::Value& v) {
    expect_u(v, "stamp_ns", 51);
    expect_u(v, "seq", 52);
    expect_e(v, "kind", "CMD_LAND", 4);
    expect_s(v, "issuer", "console@ground-1");
  });
}

TEST(GeneratedTypes, Heartbeat) {
  msg::Heartbeat s;
  s.stamp_ns(61);
  s.seq(62);
  s.vehicle("pocket1");
  s.node("edgeflow_service");
  s.host("");  // empty strings still carry the NUL terminator
  s.pid(4242);
  s.state(msg::NODE_DEGRADED);
  s.uptime_s(3600.5);
  s.received(1ull << 33);
  s.dropped(7);
  s.malformed(1);
  s.detail("flow \"stale\"\n");
  round_trip<msg::HeartbeatPubSubType>("edgeflight::msg::Heartbeat", s, [&](const ei::Value& v) {
    expect_u(v, "stamp_ns", 61);
    expect_u(v, "seq", 62);
    expect_s(v, "vehicle", "pocket1");
    expect_s(v, "node", "edgeflow_service");
    expect_s(v, "host", "");
    expect_u(v, "pid", 4242);
    expect_e(v, "state", "NODE_DEGRADED", 2);
    expect_f(v, "uptime_s", 3600.5);
    expect_u(v, "received", 1ull << 33);
    expect_u(v, "dropped", 7);
    expect_u(v, "malformed", 1);
    expect_s(v, "detail", "flow \"stale\"\n");
  });
}

TEST(GeneratedTypes, NodeInfo) {
  msg::NodeInfo s;
  s.stamp_ns(71);
  s.vehicle("pocket1");
  s.node("controller");
  s.host("air-1");
  s.pid(4343);
  s.version("controller_service 0.1.0 (commit 0123456789ab)");
  std::string yaml = "controller:\n  rate_hz: 200\n";
  yaml += std::string(3000, '#');  // longer than the 255 bytes fastddsgen assumes for unbounded strings
  s.config_yaml(yaml);
  round_trip<msg::NodeInfoPubSubType>("edgeflight::msg::NodeInfo", s, [&](const ei::Value& v) {
    expect_u(v, "stamp_ns", 71);
    expect_s(v, "vehicle", "pocket1");
    expect_s(v, "node", "controller");
    expect_s(v, "host", "air-1");
    expect_u(v, "pid", 4343);
    expect_s(v, "version", "controller_service 0.1.0 (commit 0123456789ab)");
    expect_s(v, "config_yaml", yaml);
  });
}

TEST(GeneratedTypes, SchemaTextIsTheIdlFile) {
  const auto text = ei::builtin_registry().schema_text("edgeflight::msg::StereoFrame");
  ASSERT_TRUE(text.has_value());
  EXPECT_NE(text->find("struct StereoFrame"), std::string::npos);
  EXPECT_NE(text->find("MAX_IMAGE_BYTES"), std::string::npos);
  // The schema text alone is enough to rebuild the type (MCAP readers only have this).
  ei::TypeRegistry alone;
  alone.add_idl("StereoFrame", *text);
  EXPECT_NE(alone.find_struct("edgeflight::msg::StereoFrame"), nullptr);
  EXPECT_FALSE(ei::builtin_registry().schema_text("edgeflight::msg::Nope").has_value());
}
