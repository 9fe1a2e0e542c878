#include "discovery.hpp"

#include <fastdds/rtps/builtin/data/ParticipantProxyData.h>
#include <fastdds/rtps/builtin/data/ReaderProxyData.h>
#include <fastdds/rtps/builtin/data/WriterProxyData.h>
#include <fastdds/rtps/participant/ParticipantDiscoveryInfo.h>
#include <fastdds/rtps/reader/ReaderDiscoveryInfo.h>
#include <fastdds/rtps/writer/WriterDiscoveryInfo.h>

#include <sstream>

namespace edgeflight::efctl {

namespace rtps = eprosima::fastrtps::rtps;
namespace dds = eprosima::fastdds::dds;

std::string guid_prefix_string(const rtps::GuidPrefix_t& p) {
  std::ostringstream os;
  os << p;
  return os.str();
}

namespace {
std::string guid_string(const rtps::GUID_t& g) {
  std::ostringstream os;
  os << g;
  return os.str();
}
}  // namespace

void DiscoveryListener::on_participant_discovery(dds::DomainParticipant*, rtps::ParticipantDiscoveryInfo&& info) {
  const std::string prefix = guid_prefix_string(info.info.m_guid.guidPrefix);
  std::lock_guard l(m_);
  if (info.status == rtps::ParticipantDiscoveryInfo::DISCOVERED_PARTICIPANT ||
      info.status == rtps::ParticipantDiscoveryInfo::CHANGED_QOS_PARTICIPANT) {
    participants_[prefix] = info.info.m_participantName.to_string();
  } else {
    participants_.erase(prefix);
    for (auto it = endpoints_.begin(); it != endpoints_.end();) {
      it = it->first.rfind(prefix, 0) == 0 ? endpoints_.erase(it) : std::next(it);
    }
  }
}

template <typename ProxyData>
void DiscoveryListener::record(const ProxyData& data, bool writer, bool removed) {
  const std::string id = guid_string(data.guid());
  const std::string prefix = guid_prefix_string(data.guid().guidPrefix);
  std::lock_guard l(m_);
  if (prefix == own_prefix_) return;
  if (removed) {
    endpoints_.erase(id);
    return;
  }
  EndpointInfo e;
  e.topic = data.topicName().to_string();
  e.type = data.typeName().to_string();
  e.participant = prefix;
  e.writer = writer;
  e.reliable = data.m_qos.m_reliability.kind == dds::RELIABLE_RELIABILITY_QOS;
  e.transient_local = data.m_qos.m_durability.kind != dds::VOLATILE_DURABILITY_QOS;
  endpoints_[id] = e;
}

void DiscoveryListener::on_publisher_discovery(dds::DomainParticipant*, rtps::WriterDiscoveryInfo&& info) {
  record(info.info, true, info.status == rtps::WriterDiscoveryInfo::REMOVED_WRITER);
}

void DiscoveryListener::on_subscriber_discovery(dds::DomainParticipant*, rtps::ReaderDiscoveryInfo&& info) {
  record(info.info, false, info.status == rtps::ReaderDiscoveryInfo::REMOVED_READER);
}

std::string DiscoveryListener::participant_name(const std::string& prefix) const {
  auto it = participants_.find(prefix);
  return it == participants_.end() ? prefix : it->second;
}

std::vector<std::string> DiscoveryListener::participants() const {
  std::lock_guard l(m_);
  std::vector<std::string> out;
  for (const auto& [prefix, name] : participants_) out.push_back(name + "  (" + prefix + ")");
  return out;
}

std::map<std::string, TopicInfo> DiscoveryListener::topics() const {
  std::lock_guard l(m_);
  std::map<std::string, TopicInfo> out;
  for (const auto& [id, e] : endpoints_) {
    auto& t = out[e.topic];
    t.name = e.topic;
    t.types.insert(e.type);
    if (e.writer) {
      ++t.writers;
      t.reliable = t.reliable || e.reliable;
      t.transient_local = t.transient_local || e.transient_local;
    } else {
      ++t.readers;
    }
  }
  return out;
}

bool DiscoveryListener::writer_for(const std::string& topic, EndpointInfo& out) const {
  std::lock_guard l(m_);
  for (const auto& [id, e] : endpoints_) {
    if (e.writer && e.topic == topic) {
      out = e;
      out.participant = participant_name(e.participant);
      return true;
    }
  }
  return false;
}

bool DiscoveryListener::endpoint_for(const std::string& topic, EndpointInfo& out, bool& readers_reliable) const {
  if (writer_for(topic, out)) {
    readers_reliable = out.reliable;
    return true;
  }
  std::lock_guard l(m_);
  bool found = false;
  readers_reliable = false;
  for (const auto& [id, e] : endpoints_) {
    if (e.topic != topic) continue;
    if (!found) {
      out = e;
      out.participant = participant_name(e.participant);
    }
    found = true;
    readers_reliable = readers_reliable || e.reliable;
  }
  return found;
}

std::map<std::string, std::string> DiscoveryListener::participant_names() const {
  std::lock_guard l(m_);
  auto out = participants_;
  out.erase(own_prefix_);
  return out;
}

}  // namespace edgeflight::efctl
