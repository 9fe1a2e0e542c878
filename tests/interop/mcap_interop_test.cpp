// Interoperability: recordings (every EdgeFlight topic type) written by ef_mcap with payloads serialized by the generated
// PubSubTypes are read by the official MCAP TypeScript reader (@mcap/core, CRCs validated) and
// decoded by Foxglove's OMG-IDL/CDR decoders into exactly the published values
// (tests/interop/verify_mcap.mjs does the reading and comparing).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>

#include "CommandPubSubTypes.h"
#include "ControllerStatusPubSubTypes.h"
#include "EdgeFlowResultPubSubTypes.h"
#include "GroundTruthPubSubTypes.h"
#include "HeartbeatPubSubTypes.h"
#include "ImuSamplePubSubTypes.h"
#include "NodeInfoPubSubTypes.h"
#include "StereoFramePubSubTypes.h"
#include "AttitudeSetpointPubSubTypes.h"
#include "VelocityEstimatePubSubTypes.h"
#include "VelocityReferencePubSubTypes.h"
#include "edgeflight/introspection/cdr.hpp"
#include "edgeflight/introspection/print.hpp"
#include "edgeflight/mcap/mcap.hpp"

namespace ei = edgeflight::introspection;
namespace em = edgeflight::mcap;
namespace msg = edgeflight::msg;
namespace fs = std::filesystem;

namespace {

fs::path source_dir() {
  const char* s = std::getenv("EF_SOURCE_DIR");
  return s != nullptr ? fs::path(s) : fs::path(EF_INTEROP_SOURCE_DIR);
}

struct Recorded {
  std::string topic;
  std::uint64_t log_ns = 0, publish_ns = 0;
  std::string json;
};

void write_expected(const fs::path& path, const std::vector<Recorded>& expected) {
  std::ofstream f(path);
  f << "[\n";
  for (std::size_t k = 0; k < expected.size(); ++k) {
    const auto& e = expected[k];
    f << (k ? ",\n" : "") << "{\"topic\":\"" << e.topic << "\",\"log_time\":" << e.log_ns
      << ",\"publish_time\":" << e.publish_ns << ",\"value\":" << e.json << "}";
  }
  f << "\n]\n";
}

class Recording {
 public:
  Recording(const fs::path& path, em::Compression c) {
    em::WriterOptions o;
    o.compression = c;
    o.chunk_size_bytes = 16 * 1024;  // several chunks
    EXPECT_TRUE(writer_.open(path.string(), o)) << writer_.error();
  }

  template <class PubSub, class T>
  void add(const std::string& topic, const std::string& type_name, T& sample, std::uint64_t log_ns,
           std::uint64_t publish_ns) {
    PubSub type;
    eprosima::fastrtps::rtps::SerializedPayload_t payload(type.getSerializedSizeProvider(&sample)());
    ASSERT_TRUE(type.serialize(&sample, &payload));
    const std::span<const std::uint8_t> bytes(payload.data, payload.length);
    auto found = channels_.find(topic);
    if (found == channels_.end()) {
      const auto text = ei::builtin_registry().schema_text(type_name);
      ASSERT_TRUE(text.has_value()) << type_name;
      const auto schema = writer_.add_schema(type_name, "omgidl", *text);
      ASSERT_NE(schema, 0) << writer_.error();
      const em::Metadata qos = {{"reliability", "best_effort"}, {"durability", "volatile"}, {"history_depth", "5"}};
      found = channels_.emplace(topic, writer_.add_channel(schema, topic, "cdr", qos)).first;
      ASSERT_NE(found->second, 0) << writer_.error();
    }
    ASSERT_TRUE(writer_.write(found->second, sequence_++, log_ns, publish_ns, bytes)) << writer_.error();
    const auto decoded = ei::decode_cdr(ei::builtin_registry(), type_name, bytes);
    ASSERT_TRUE(decoded.ok) << decoded.error;
    expected_.push_back({topic, log_ns, publish_ns, ei::to_json(decoded.value)});
  }

  // A Metadata record, listed in `records_` (RECORDS.json of verify_mcap.mjs) with all its values.
  void metadata(const std::string& name, const em::Metadata& values) {
    ASSERT_TRUE(writer_.write_metadata(name, values)) << writer_.error();
    records_.metadata.push_back({name, values});
  }
  // The file at `path` as an Attachment record.
  void attach(const std::string& name, const std::string& media_type, const fs::path& path, std::uint64_t log_ns) {
    std::ifstream f(path, std::ios::binary);
    const std::vector<std::uint8_t> data((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    ASSERT_TRUE(writer_.write_attachment(name, media_type, data, log_ns, log_ns - 1)) << writer_.error();
    records_.attachments.push_back({name, media_type, path});
  }

  std::vector<Recorded> finish(const fs::path& expected_path) {
    EXPECT_TRUE(writer_.close()) << writer_.error();
    write_expected(expected_path, expected_);
    write_records(fs::path(expected_path).replace_extension(".records.json"));
    return expected_;
  }

 private:
  em::Writer writer_;
  std::map<std::string, std::uint16_t> channels_;
  std::uint32_t sequence_ = 0;
  std::vector<Recorded> expected_;
  struct {
    std::vector<std::pair<std::string, em::Metadata>> metadata;
    struct Attached {
      std::string name, media_type;
      fs::path file;
    };
    std::vector<Attached> attachments;
  } records_;

  void write_records(const fs::path& path) const {
    std::ofstream f(path);
    f << "{\"metadata\": [";
    for (std::size_t k = 0; k < records_.metadata.size(); ++k) {
      ei::Value values;
      values.kind = ei::Value::Kind::kStruct;
      for (const auto& [key, v] : records_.metadata[k].second) {
        ei::Value s;
        s.kind = ei::Value::Kind::kString;
        s.s = v;
        values.fields.emplace_back(key, s);
      }
      f << (k ? ", " : "") << "{\"name\": \"" << records_.metadata[k].first << "\", \"values\": " << ei::to_json(values) << "}";
    }
    f << "], \"attachments\": [";
    for (std::size_t k = 0; k < records_.attachments.size(); ++k) {
      const auto& a = records_.attachments[k];
      f << (k ? ", " : "") << "{\"name\": \"" << a.name << "\", \"media_type\": \"" << a.media_type << "\", \"file\": \""
        << a.file.string() << "\"}";
    }
    f << "]}\n";
  }
};

std::vector<Recorded> write_flight(const fs::path& path, const fs::path& expected, em::Compression c) {
  Recording rec(path, c);
  const std::uint64_t t0 = 1'765'500'000'000'000'000ull;  // beyond 2^53: must stay exact
  // Before the chunks, so that they survive the truncation of the recover test.
  rec.metadata("edgeflight", {{"version", "efctl 0.1.0 (commit 0123456789ab)"}, {"command", "efctl record -o 'a b.mcap'"}});
  rec.metadata("config/pocket1/controller", {{"yaml", "controller:\n  rate_hz: 200\n  name: \"\xce\xb1\"\n"}, {"pid", "31337"}});
  rec.attach("demo_flight.yaml", "application/yaml", source_dir() / "deploy/launch/demo_flight.yaml", t0 + 1);
  for (int k = 0; k < 30; ++k) {
    const std::uint64_t stamp = t0 + static_cast<std::uint64_t>(k) * 40'000'000ull;
    msg::StereoFrame f;
    f.stamp_ns(stamp);
    f.seq(static_cast<std::uint32_t>(k));
    f.width_px(32);
    f.height_px(24);
    f.exposure_s(0.001f * static_cast<float>(k + 1));
    f.source("sim");
    std::vector<std::uint8_t> left(32 * 24), right(32 * 24);
    for (std::size_t p = 0; p < left.size(); ++p) {
      left[p] = static_cast<std::uint8_t>(p * 3 + static_cast<std::size_t>(k));
      right[p] = static_cast<std::uint8_t>(p ^ static_cast<std::size_t>(k * 7));
    }
    f.left(left);
    f.right(right);
    rec.add<msg::StereoFramePubSubType>("pocket1/hw/stereo_frame", "edgeflight::msg::StereoFrame", f, stamp + 2'000'000,
                                        stamp);
    for (int i = 0; i < 8; ++i) {
      const std::uint64_t s = stamp + static_cast<std::uint64_t>(i) * 5'000'000ull + 1;
      msg::ImuSample imu;
      imu.stamp_ns(s);
      imu.seq(static_cast<std::uint32_t>(k * 8 + i));
      imu.gyro_rad_s({0.01 * i, -0.2 / (k + 1), 1.0 / 3.0});
      imu.accel_m_s2({0.1, -0.1 * k, -9.80665});
      imu.accel_valid(i % 2 == 0);
      imu.derived(false);
      rec.add<msg::ImuSamplePubSubType>("pocket1/hw/imu", "edgeflight::msg::ImuSample", imu, s + 300'000, s);
    }
    msg::EdgeFlowResult r;
    r.stamp_ns(stamp + 3'000'000);
    r.seq(static_cast<std::uint32_t>(k));
    r.source_stamp_ns(stamp);
    r.source_seq(static_cast<std::uint32_t>(k));
    r.flow_x_px(0.1f * static_cast<float>(k) - 1.3f);
    r.flow_y_px(1.0f / 3.0f);
    r.div_x(-1e-3f);
    r.div_y(std::numeric_limits<float>::denorm_min());
    r.height_m(0.95f);
    r.height_valid(true);
    r.disparity_px(6.25f);
    r.quality_x(0.7f);
    r.quality_y(0.6f);
    r.horizon_x(static_cast<std::uint16_t>(1 + k % 10));
    r.horizon_y(2);
    r.dt_s(0.04f);
    r.search_offset_x_px(-0.5f);
    r.search_offset_y_px(0.25f);
    r.compute_us(812.5f);
    rec.add<msg::EdgeFlowResultPubSubType>("pocket1/edgeflow/flow", "edgeflight::msg::EdgeFlowResult", r,
                                           stamp + 3'500'000, stamp + 3'000'000);
    msg::VelocityEstimate ve;
    ve.stamp_ns(stamp + 3'600'000);
    ve.seq(static_cast<std::uint32_t>(k));
    ve.source_stamp_ns(stamp);
    ve.v_B_m_s({0.1 * k, -0.05, 0.0});
    ve.v_raw_B_m_s({0.11 * k, -0.06, 0.001});
    ve.height_m(0.95);
    ve.quality(0.7f);
    ve.valid(k > 0);
    rec.add<msg::VelocityEstimatePubSubType>("pocket1/control/velocity", "edgeflight::msg::VelocityEstimate", ve,
                                             stamp + 3'700'000, stamp + 3'600'000);
    msg::AttitudeSetpoint sp;
    sp.stamp_ns(stamp + 3'800'000);
    sp.seq(static_cast<std::uint32_t>(k));
    sp.source_stamp_ns(stamp);
    sp.roll_rad(-0.01 * k);
    sp.pitch_rad(0.02);
    sp.yaw_rate_rad_s(0.0);
    sp.height_ref_m(1.0);
    sp.armed(true);
    rec.add<msg::AttitudeSetpointPubSubType>("pocket1/control/attitude_setpoint", "edgeflight::msg::AttitudeSetpoint",
                                             sp, stamp + 3'900'000, stamp + 3'800'000);
    if (k % 10 == 0) {
      msg::VelocityReference vr;
      vr.stamp_ns(stamp + 5);
      vr.seq(static_cast<std::uint32_t>(k / 10));
      vr.v_B_m_s({0.0, k % 20 == 0 ? 0.5 : -0.5, 0.0});
      vr.ttl_s(0.3);
      rec.add<msg::VelocityReferencePubSubType>("pocket1/ground/velocity_reference", "edgeflight::msg::VelocityReference",
                                                vr, stamp + 6, stamp + 5);
    }
    msg::GroundTruth g;
    g.stamp_ns(stamp + 1);
    g.seq(static_cast<std::uint32_t>(k));
    g.p_W_m({0.01 * k, -0.02 * k, -1.0});
    g.v_W_m_s({0.25, 0.0, 0.0});
    g.v_B_m_s({0.25, -0.0, 1e-300});
    g.q_WB({1.0, 0.0, 0.0, 0.0});
    g.rpy_rad({0.0, 0.0, 0.0});
    g.w_B_rad_s({0.0, 0.0, 0.0});
    g.height_m(k % 5 == 0 ? std::nan("") : 1.0);  // NaN must arrive as NaN (JSON null)
    g.velocity_valid(k % 5 != 0);
    rec.add<msg::GroundTruthPubSubType>("pocket1/hw/ground_truth", "edgeflight::msg::GroundTruth", g, stamp + 400'000,
                                        stamp + 1);
  }
  msg::ControllerStatus st;
  st.stamp_ns(t0 + 7);
  st.seq(1);
  st.mode(msg::MODE_VELOCITY);
  st.failsafe_reason(msg::FAILSAFE_REFERENCE_STALE);
  st.flow_age_s(0.04);
  st.imu_age_s(0.002);
  st.reference_age_s(0.5);
  st.last_command_seq(12);
  st.v_ref_B_m_s({0.0, 0.5, 0.0});
  rec.add<msg::ControllerStatusPubSubType>("pocket1/control/status", "edgeflight::msg::ControllerStatus", st, t0 + 9,
                                           t0 + 7);
  msg::Command cmd;
  cmd.stamp_ns(t0 + 11);
  cmd.seq(12);
  cmd.kind(msg::CMD_ENGAGE);
  cmd.issuer("console \"α\"\n");
  rec.add<msg::CommandPubSubType>("pocket1/ground/command", "edgeflight::msg::Command", cmd, t0 + 13, t0 + 11);
  msg::Heartbeat hb;
  hb.stamp_ns(t0 + 17);
  hb.seq(3);
  hb.vehicle("pocket1");
  hb.node("controller_service");
  hb.host("host-1");
  hb.pid(31337);
  hb.state(msg::NODE_ACTIVE);
  hb.uptime_s(12.5);
  hb.received((1ull << 60) + 1);  // not representable as a double
  hb.dropped(18446744073709551615ull);
  hb.malformed(0);
  hb.detail("");
  rec.add<msg::HeartbeatPubSubType>("edgeflight/heartbeat", "edgeflight::msg::Heartbeat", hb, t0 + 19, t0 + 17);
  msg::NodeInfo ni;
  ni.stamp_ns(t0 + 21);
  ni.vehicle("pocket1");
  ni.node("controller");
  ni.host("host-1");
  ni.pid(31337);
  ni.version("controller_service 0.1.0 (commit 0123456789ab)");
  ni.config_yaml("controller:\n  rate_hz: 200\n" + std::string(2000, '#') + "\n");
  rec.add<msg::NodeInfoPubSubType>("edgeflight/node_info", "edgeflight::msg::NodeInfo", ni, t0 + 23, t0 + 21);
  return rec.finish(expected);
}

// Runs the node verifier (with the metadata/attachment expectations when `records` is given);
// returns its exit status and output.
int run_verifier(const fs::path& file, const fs::path& expected, std::string& output, const fs::path& records = {}) {
  const fs::path script = source_dir() / "tests/interop/verify_mcap.mjs";
  const std::string cmd = "node '" + script.string() + "' '" + file.string() + "' '" + expected.string() + "'" +
                          (records.empty() ? std::string() : " --records '" + records.string() + "'") + " 2>&1";
  FILE* p = ::popen(cmd.c_str(), "r");
  if (p == nullptr) return -1;
  char buf[4096];
  while (std::fgets(buf, sizeof buf, p) != nullptr) output += buf;
  const int status = ::pclose(p);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

class InteropFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    const fs::path modules = source_dir() / "tests/interop/node_modules";
    if (!fs::exists(modules / "@mcap/core"))
      GTEST_SKIP() << modules << " is missing: run `npm ci` in tests/interop (./edgeflight setup does)";
    dir_ = fs::temp_directory_path() / ("ef_interop_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ec;
    if (!dir_.empty()) fs::remove_all(dir_, ec);
  }
  fs::path dir_;
};

class Interop : public InteropFiles, public ::testing::WithParamInterface<em::Compression> {};

std::string name_of(em::Compression c) {
  return c == em::Compression::kNone ? "none" : std::string(em::compression_name(c));
}

}  // namespace

TEST_P(Interop, OfficialReaderDecodesExactlyThePublishedValues) {
  const fs::path file = dir_ / ("flight_" + name_of(GetParam()) + ".mcap");
  const fs::path expected = dir_ / "expected.json";
  write_flight(file, expected, GetParam());
  const fs::path records = dir_ / "expected.records.json";
  std::string out;
  const int rc = run_verifier(file, expected, out, records);
  std::printf("%s", out.c_str());
  EXPECT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("verify_mcap: OK"), std::string::npos) << out;
  EXPECT_NE(out.find("2 metadata (edgeflight, config/pocket1/controller), 1 attachments (demo_flight.yaml)"),
            std::string::npos) << out;

  // A recovered copy is just as valid for the official reader.
  const fs::path fixed = dir_ / "recovered.mcap";
  em::WriterOptions o;
  o.compression = GetParam();
  const auto rr = em::recover(file.string(), fixed.string(), o);
  ASSERT_TRUE(rr.ok) << rr.error;
  out.clear();
  EXPECT_EQ(run_verifier(fixed, expected, out, records), 0) << out;
}

TEST_P(Interop, RecoveredTruncatedRecordingIsValidForTheOfficialReader) {
  // As after SIGKILL: the file ends in the middle of a chunk and has no summary.
  const fs::path file = dir_ / "flight.mcap";
  const auto all = write_flight(file, dir_ / "all.json", GetParam());
  const auto size = fs::file_size(file);
  fs::resize_file(file, size * 3 / 5);
  const fs::path fixed = dir_ / "recovered.mcap";
  em::WriterOptions o;
  o.compression = GetParam();
  const auto rr = em::recover(file.string(), fixed.string(), o);
  ASSERT_TRUE(rr.ok) << rr.error;
  EXPECT_FALSE(rr.input.complete);
  ASSERT_GT(rr.input.messages, 0u);
  ASSERT_LT(rr.input.messages, all.size());
  // The recording is in write order, so the survivors are a prefix of what was published.
  const std::vector<Recorded> survivors(all.begin(), all.begin() + static_cast<std::ptrdiff_t>(rr.input.messages));
  write_expected(dir_ / "survivors.json", survivors);
  std::string out;
  EXPECT_EQ(run_verifier(fixed, dir_ / "survivors.json", out, dir_ / "all.records.json"), 0) << out;
}

TEST_F(InteropFiles, VerifierCatchesWrongValues) {
  // The check must be able to fail: each edit changes one published value in the expectation.
  const fs::path file = dir_ / "flight.mcap";
  const fs::path expected = dir_ / "expected.json";
  write_flight(file, expected, em::Compression::kZstd);
  std::ifstream in(expected);
  const std::string original((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::pair<std::string, std::string> edits[] = {
      {"\"pid\":31337", "\"pid\":31338"},
      {"\"received\":1152921504606846977", "\"received\":1152921504606846976"},  // only BigInt sees this
      {"\"flow_y_px\":0.3333333432674408", "\"flow_y_px\":0.3333333333333333"},  // float32 vs double
      {"\"height_m\":null", "\"height_m\":0"},                                     // NaN
      {"\"mode\":\"MODE_VELOCITY\"", "\"mode\":\"MODE_HOVER\""},                   // enum by name
      {"\"issuer\":\"console", "\"issuer\":\"Console"},
      {"\"topic\":\"pocket1/ground/command\"", "\"topic\":\"pocket1/ground/commands\""},
  };
  for (const auto& [from, to] : edits) {
    std::string text = original;
    const auto at = text.find(from);
    ASSERT_NE(at, std::string::npos) << from;
    text.replace(at, from.size(), to);
    std::ofstream(expected) << text;
    std::string out;
    EXPECT_EQ(run_verifier(file, expected, out), 1) << "edit " << from << " -> " << to << " not caught:\n" << out;
  }
  std::ofstream(expected) << original;
  const fs::path records = dir_ / "expected.records.json";
  std::ifstream rin(records);
  const std::string records_text((std::istreambuf_iterator<char>(rin)), std::istreambuf_iterator<char>());
  std::string out;
  ASSERT_EQ(run_verifier(file, expected, out, records), 0) << out;
  const std::pair<std::string, std::string> record_edits[] = {
      {"rate_hz: 200", "rate_hz: 201"},                                   // a metadata value
      {"\"name\": \"edgeflight\"", "\"name\": \"edgeflight2\""},            // a metadata name
      {"application/yaml", "text/yaml"},                                  // the attachment's media type
      {"deploy/launch/demo_flight.yaml", "deploy/scripts/paper_experiment.yaml"},  // its bytes
  };
  for (const auto& [from, to] : record_edits) {
    std::string text = records_text;
    const auto at = text.find(from);
    ASSERT_NE(at, std::string::npos) << from;
    text.replace(at, from.size(), to);
    std::ofstream(records) << text;
    out.clear();
    EXPECT_EQ(run_verifier(file, expected, out, records), 1) << "edit " << from << " -> " << to << " not caught:\n" << out;
  }
}

INSTANTIATE_TEST_SUITE_P(All, Interop,
                         ::testing::Values(em::Compression::kNone, em::Compression::kZstd, em::Compression::kLz4),
                         [](const auto& p) { return name_of(p.param); });
