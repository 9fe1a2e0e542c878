#include "edgeflight/runtime/qos.hpp"

#include <gtest/gtest.h>

namespace edgeflight::runtime {
namespace {

TEST(Qos, SensorIsBestEffortKeepLastSmall) {
  const auto s = summarize(builtin_writer_qos(QosPreset::kSensor));
  EXPECT_FALSE(s.reliable);
  EXPECT_FALSE(s.transient_local);
  EXPECT_FALSE(s.keep_all);
  EXPECT_GE(s.depth, 1);
  EXPECT_LE(s.depth, 10);
  EXPECT_EQ(summarize(builtin_reader_qos(QosPreset::kSensor)).reliable, false);
}

TEST(Qos, CommandIsReliableKeepLastOne) {
  for (const auto& s : {summarize(builtin_writer_qos(QosPreset::kCommand)),
                        summarize(builtin_reader_qos(QosPreset::kCommand))}) {
    EXPECT_TRUE(s.reliable);
    EXPECT_FALSE(s.transient_local);
    EXPECT_EQ(s.depth, 1);
  }
}

TEST(Qos, StateIsReliableTransientLocal) {
  for (const auto& s : {summarize(builtin_writer_qos(QosPreset::kState)),
                        summarize(builtin_reader_qos(QosPreset::kState))}) {
    EXPECT_TRUE(s.reliable);
    EXPECT_TRUE(s.transient_local);
  }
}

TEST(Qos, NamesRoundTrip) {
  for (auto p : {QosPreset::kSensor, QosPreset::kCommand, QosPreset::kState}) {
    EXPECT_EQ(parse_preset(preset_name(p)), p);
  }
  EXPECT_THROW(parse_preset("fast"), std::invalid_argument);
}

}  // namespace
}  // namespace edgeflight::runtime
