#include "edgeflight/runtime/raw_type.hpp"

#include "edgeflight/runtime/msg_traits.hpp"

#include <cstring>

namespace edgeflight::runtime {

namespace rtps = eprosima::fastrtps::rtps;

RawPubSubType::RawPubSubType(const std::string& type_name, std::uint32_t max_serialized_bytes) {
  setName(type_name.c_str());
  m_typeSize = max_serialized_bytes;
  m_isGetKeyDefined = false;
}

bool RawPubSubType::serialize(void* data, rtps::SerializedPayload_t* payload) {
  const auto* s = static_cast<RawSample*>(data);
  if (s->bytes.size() < 4 || s->bytes.size() > payload->max_size) return false;
  std::memcpy(payload->data, s->bytes.data(), s->bytes.size());
  payload->length = static_cast<std::uint32_t>(s->bytes.size());
  // The encapsulation kind is the payload's first two bytes; keep Fast DDS's view consistent.
  payload->encapsulation = static_cast<std::uint16_t>((s->bytes[0] << 8) | s->bytes[1]);
  return true;
}

bool RawPubSubType::deserialize(rtps::SerializedPayload_t* payload, void* data) {
  auto* s = static_cast<RawSample*>(data);
  s->bytes.assign(payload->data, payload->data + payload->length);
  return true;
}

std::function<std::uint32_t()> RawPubSubType::getSerializedSizeProvider(void* data) {
  return [data]() { return static_cast<std::uint32_t>(static_cast<RawSample*>(data)->bytes.size()); };
}

void* RawPubSubType::createData() { return new RawSample(); }
void RawPubSubType::deleteData(void* data) { delete static_cast<RawSample*>(data); }

bool RawPubSubType::getKey(void*, rtps::InstanceHandle_t*, bool) { return false; }

namespace {
template <typename T>
KnownType make_known() {
  typename MsgTraits<T>::PubSubType support;
  return {support.getName(), std::string(MsgTraits<T>::kIdlName), support.m_typeSize};
}
}  // namespace

const std::vector<KnownType>& known_types() {
  static const std::vector<KnownType> types = {
      make_known<msg::StereoFrame>(),       make_known<msg::ImuSample>(),
      make_known<msg::GroundTruth>(),       make_known<msg::EdgeFlowResult>(),
      make_known<msg::VelocityEstimate>(),  make_known<msg::AttitudeSetpoint>(),
      make_known<msg::ControllerStatus>(),  make_known<msg::VelocityReference>(),
      make_known<msg::Command>(),           make_known<msg::Heartbeat>(),
      make_known<msg::NodeInfo>()};
  return types;
}

const KnownType* find_known_type(const std::string& type_name) {
  for (const auto& t : known_types()) {
    if (t.type_name == type_name) return &t;
  }
  return nullptr;
}

}  // namespace edgeflight::runtime
