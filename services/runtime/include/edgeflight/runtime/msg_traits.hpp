#pragma once
// Compile-time link between a generated topic type and its Fast DDS type support.
#include <fastdds/dds/topic/TopicDataType.hpp>

#include "AttitudeSetpointPubSubTypes.h"
#include "CommandPubSubTypes.h"
#include "ControllerStatusPubSubTypes.h"
#include "EdgeFlowResultPubSubTypes.h"
#include "GroundTruthPubSubTypes.h"
#include "HeartbeatPubSubTypes.h"
#include "ImuSamplePubSubTypes.h"
#include "NodeInfoPubSubTypes.h"
#include "StereoFramePubSubTypes.h"
#include "VelocityEstimatePubSubTypes.h"
#include "VelocityReferencePubSubTypes.h"

#include <string_view>

namespace edgeflight::runtime {

// fastddsgen 2.3 does not tell Fast DDS that types made of bounded members are bounded; saying
// so lets the writer use data-sharing on one host (frames go through shared memory once).
template <typename Base>
class BoundedPubSubType : public Base {
 public:
  bool is_bounded() const override { return true; }
};

template <typename T>
struct MsgTraits;

#define EF_MSG_TRAITS(Name, Support)                          \
  template <>                                                 \
  struct MsgTraits<msg::Name> {                               \
    using PubSubType = Support;                               \
    static constexpr std::string_view kIdlName = #Name;       \
  };

EF_MSG_TRAITS(StereoFrame, BoundedPubSubType<msg::StereoFramePubSubType>)
EF_MSG_TRAITS(ImuSample, BoundedPubSubType<msg::ImuSamplePubSubType>)
EF_MSG_TRAITS(GroundTruth, BoundedPubSubType<msg::GroundTruthPubSubType>)
EF_MSG_TRAITS(EdgeFlowResult, BoundedPubSubType<msg::EdgeFlowResultPubSubType>)
EF_MSG_TRAITS(VelocityEstimate, BoundedPubSubType<msg::VelocityEstimatePubSubType>)
EF_MSG_TRAITS(AttitudeSetpoint, BoundedPubSubType<msg::AttitudeSetpointPubSubType>)
EF_MSG_TRAITS(ControllerStatus, BoundedPubSubType<msg::ControllerStatusPubSubType>)
EF_MSG_TRAITS(VelocityReference, BoundedPubSubType<msg::VelocityReferencePubSubType>)
EF_MSG_TRAITS(Command, BoundedPubSubType<msg::CommandPubSubType>)
EF_MSG_TRAITS(Heartbeat, BoundedPubSubType<msg::HeartbeatPubSubType>)
EF_MSG_TRAITS(NodeInfo, BoundedPubSubType<msg::NodeInfoPubSubType>)

#undef EF_MSG_TRAITS

}  // namespace edgeflight::runtime
