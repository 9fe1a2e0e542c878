#pragma once
// What a participant learns about the domain through discovery: participants and the topics
// their writers and readers use. Filled from Fast DDS threads, read by the tool's thread.
#include <fastdds/dds/domain/DomainParticipantListener.hpp>

#include <cstdint>
#include <map>
#include <mutex>
#include <set>
#include <string>
#include <vector>

namespace edgeflight::efctl {

struct EndpointInfo {
  std::string topic;
  std::string type;
  std::string participant;  // participant name, e.g. "pocket1/edgeflow_service"
  bool writer = true;
  bool reliable = false;
  bool transient_local = false;
};

struct TopicInfo {
  std::string name;
  std::set<std::string> types;
  int writers = 0;
  int readers = 0;
  bool reliable = false;         // true if any writer is reliable
  bool transient_local = false;  // true if any writer is transient-local
};

class DiscoveryListener : public eprosima::fastdds::dds::DomainParticipantListener {
 public:
  void on_participant_discovery(eprosima::fastdds::dds::DomainParticipant*,
                                eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) override;
  void on_publisher_discovery(eprosima::fastdds::dds::DomainParticipant*,
                              eprosima::fastrtps::rtps::WriterDiscoveryInfo&& info) override;
  void on_subscriber_discovery(eprosima::fastdds::dds::DomainParticipant*,
                               eprosima::fastrtps::rtps::ReaderDiscoveryInfo&& info) override;

  // Our own participant's endpoints are excluded (a tool must not list itself).
  void set_own_prefix(const std::string& guid_prefix) {
    std::lock_guard l(m_);
    own_prefix_ = guid_prefix;
  }

  std::vector<std::string> participants() const;
  std::map<std::string, TopicInfo> topics() const;
  // The first live writer seen on `topic`, if any.
  bool writer_for(const std::string& topic, EndpointInfo& out) const;
  // Any live endpoint on `topic`, a writer if there is one (its type and QoS are what a new
  // writer must match); `readers_reliable` tells whether any reader asks for reliable delivery.
  bool endpoint_for(const std::string& topic, EndpointInfo& out, bool& readers_reliable) const;
  // guid prefix -> participant name, of the participants seen (ours excluded).
  std::map<std::string, std::string> participant_names() const;

 private:
  std::string participant_name(const std::string& prefix) const;
  template <typename ProxyData>
  void record(const ProxyData& data, bool writer, bool removed);

  mutable std::mutex m_;
  std::string own_prefix_;
  std::map<std::string, std::string> participants_;  // guid prefix -> name
  std::map<std::string, EndpointInfo> endpoints_;     // endpoint guid -> info
};

std::string guid_prefix_string(const eprosima::fastrtps::rtps::GuidPrefix_t& p);

}  // namespace edgeflight::efctl
