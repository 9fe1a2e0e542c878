#include "edgeflight/ros2_msgs/msg_package.hpp"

#include <gtest/gtest.h>

#include <map>
#include <sstream>

namespace edgeflight::ros2_msgs {
namespace {

namespace intro = edgeflight::introspection;

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream is(text);
  for (std::string l; std::getline(is, l);) out.push_back(l);
  return out;
}

// The field and constant lines (comments and blank lines dropped).
std::vector<std::string> body(const std::string& text) {
  std::vector<std::string> out;
  for (const auto& l : lines(text))
    if (!l.empty() && l[0] != '#') out.push_back(l);
  return out;
}

std::string msg(const std::string& name) { return msg_text(intro::builtin_registry(), "edgeflight::msg::" + name); }

TEST(Ros2Msgs, EveryIdlStructBecomesAMessage) {
  const auto files = package_files(intro::builtin_registry(), "1.2.3");
  std::map<std::string, std::string> by_path;
  for (const auto& f : files) by_path[f.path] = f.text;
  for (const char* n : {"StereoFrame", "ImuSample", "GroundTruth", "EdgeFlowResult", "VelocityEstimate",
                        "AttitudeSetpoint", "ControllerStatus", "VelocityReference", "Command", "Heartbeat", "NodeInfo"}) {
    ASSERT_EQ(by_path.count(std::string("msg/") + n + ".msg"), 1u) << n;
    EXPECT_NE(by_path["CMakeLists.txt"].find(std::string("\"msg/") + n + ".msg\""), std::string::npos) << n;
  }
  // One .msg per IDL struct (no more, no less) plus package.xml and CMakeLists.txt.
  EXPECT_EQ(by_path.size(), intro::builtin_registry().struct_names().size() + 2);
  EXPECT_NE(by_path["package.xml"].find("<name>edgeflight_msgs</name>"), std::string::npos);
  EXPECT_NE(by_path["package.xml"].find("<version>1.2.3</version>"), std::string::npos);
  EXPECT_NE(by_path["package.xml"].find("<member_of_group>rosidl_interface_packages</member_of_group>"),
            std::string::npos);
  EXPECT_NE(by_path["CMakeLists.txt"].find("rosidl_generate_interfaces(${PROJECT_NAME}"), std::string::npos);
  EXPECT_THROW(package_files(intro::builtin_registry(), "1.2"), std::invalid_argument);
}

TEST(Ros2Msgs, ImuSampleWholeBody) {
  EXPECT_EQ(body(msg("ImuSample")),
            (std::vector<std::string>{"uint64 stamp_ns", "uint32 seq", "float64[3] gyro_rad_s",
                                      "float64[3] accel_m_s2", "bool accel_valid", "bool derived"}));
}

TEST(Ros2Msgs, StereoFrameBoundedStringSequencesAndConst) {
  EXPECT_EQ(body(msg("StereoFrame")),
            (std::vector<std::string>{"uint32 MAX_IMAGE_BYTES=307200", "uint64 stamp_ns", "uint32 seq",
                                      "uint16 width_px", "uint16 height_px", "float32 exposure_s",
                                      "string<=31 source", "uint8[<=307200] left", "uint8[<=307200] right"}));
}

TEST(Ros2Msgs, EnumsBecomeUint32WithConstants) {
  const auto cmd = body(msg("Command"));
  EXPECT_EQ(cmd, (std::vector<std::string>{"uint32 CMD_ARM=0", "uint32 CMD_DISARM=1", "uint32 CMD_ENGAGE=2",
                                           "uint32 CMD_HOVER=3", "uint32 CMD_LAND=4", "uint32 CMD_TAKE_CONTROL=5",
                                           "uint32 CMD_KILL=6", "uint64 stamp_ns", "uint32 seq", "uint32 kind",
                                           "string<=63 issuer"}));
  const auto status = body(msg("ControllerStatus"));
  for (const char* l : {"uint32 MODE_FAILSAFE=5", "uint32 FAILSAFE_LINK_LOST=7", "uint32 RESULT_NOT_HOLDER=4",
                        "uint32 mode", "uint32 failsafe_reason", "uint32 last_command_result",
                        "float64[3] v_ref_b_m_s", "string<=95 last_command_reason"}) {
    EXPECT_NE(std::find(status.begin(), status.end(), l), status.end()) << l;
  }
  const auto hb = body(msg("Heartbeat"));
  EXPECT_NE(std::find(hb.begin(), hb.end(), "uint32 NODE_STOPPING=3"), hb.end());
  EXPECT_NE(std::find(hb.begin(), hb.end(), "string<=255 detail"), hb.end());
}

TEST(Ros2Msgs, FieldNamesAreLowerCased) {
  const auto gt = body(msg("GroundTruth"));
  for (const char* l : {"float64[3] p_w_m", "float64[4] q_wb", "float64[3] w_b_rad_s", "bool on_ground"}) {
    EXPECT_NE(std::find(gt.begin(), gt.end(), l), gt.end()) << l;
  }
  const auto flow = body(msg("EdgeFlowResult"));
  for (const char* l : {"float32 flow_x_px", "uint16 horizon_x", "float64[3] dtheta_x_b_rad", "bool rotation_valid"}) {
    EXPECT_NE(std::find(flow.begin(), flow.end(), l), flow.end()) << l;
  }
}

intro::TypeRegistry parse(const std::string& text) {
  intro::TypeRegistry r;
  r.add_idl("T", text);
  return r;
}

TEST(Ros2Msgs, NestedStructsArraysAndOtherPrimitives) {
  const auto r = parse(R"(module edgeflight { module msg {
    const double GAIN = 0.5;
    const string NAME = "a\"b";
    struct Inner { long a; short b; long long c; };
    struct Outer { Inner one; sequence<Inner, 4> some; sequence<double> any; string text; Inner grid[2][3]; };
  }; };)");
  EXPECT_EQ(body(msg_text(r, "edgeflight::msg::Inner")),
            (std::vector<std::string>{"float64 GAIN=0.5", "string NAME=\"a\\\"b\"", "int32 a", "int16 b", "int64 c"}));
  const auto outer = body(msg_text(r, "edgeflight::msg::Outer"));
  EXPECT_EQ(std::vector<std::string>(outer.begin() + 2, outer.end()),
            (std::vector<std::string>{"Inner one", "Inner[<=4] some", "float64[] any", "string text", "Inner[6] grid"}));
}

TEST(Ros2Msgs, RefusesWhatRos2CannotExpress) {
  // Two fields the same once lower-cased.
  EXPECT_THROW(msg_text(parse("module edgeflight { module msg { struct A { long v_B; long v_b; }; }; };"),
                        "edgeflight::msg::A"),
               std::invalid_argument);
  // Field names ROS 2 refuses.
  EXPECT_THROW(msg_text(parse("module edgeflight { module msg { struct A { long a__b; }; }; };"), "edgeflight::msg::A"),
               std::invalid_argument);
  EXPECT_THROW(msg_text(parse("module edgeflight { module msg { struct A { long a_; }; }; };"), "edgeflight::msg::A"),
               std::invalid_argument);
  // A sequence of sequences.
  EXPECT_THROW(msg_text(parse("module edgeflight { module msg { typedef sequence<long> L; struct A { sequence<L> x; }; }; };"),
                        "edgeflight::msg::A"),
               std::invalid_argument);
  // Outside the message module, or not PascalCase.
  EXPECT_THROW(msg_text(parse("module other { struct A { long x; }; };"), "other::A"), std::invalid_argument);
  EXPECT_THROW(msg_text(parse("module edgeflight { module msg { struct a_b { long x; }; }; };"), "edgeflight::msg::a_b"),
               std::invalid_argument);
}

}  // namespace
}  // namespace edgeflight::ros2_msgs
