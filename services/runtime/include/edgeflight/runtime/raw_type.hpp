#pragma once
// A type support that keeps the serialized payload as bytes (encapsulation header included).
// Tools (echo, record, play) subscribe and publish any EdgeFlight topic with it and decode
// through the IDL texts, so they need no compile-time knowledge of the type. DDS matches
// types by name, so a RawPubSubType named like the real type interoperates with it.
#include <fastdds/dds/topic/TopicDataType.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace edgeflight::runtime {

struct RawSample {
  std::vector<std::uint8_t> bytes;
};

class RawPubSubType : public eprosima::fastdds::dds::TopicDataType {
 public:
  RawPubSubType(const std::string& type_name, std::uint32_t max_serialized_bytes);

  bool serialize(void* data, eprosima::fastrtps::rtps::SerializedPayload_t* payload) override;
  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data) override;
  std::function<std::uint32_t()> getSerializedSizeProvider(void* data) override;
  void* createData() override;
  void deleteData(void* data) override;
  bool getKey(void* data, eprosima::fastrtps::rtps::InstanceHandle_t* handle, bool force_md5) override;
};

// Known EdgeFlight types: fully scoped name, IDL file stem and maximum serialized size.
struct KnownType {
  std::string type_name;  // e.g. "edgeflight::msg::StereoFrame"
  std::string idl_name;   // e.g. "StereoFrame"
  std::uint32_t max_serialized_bytes;
};
const std::vector<KnownType>& known_types();
const KnownType* find_known_type(const std::string& type_name);

}  // namespace edgeflight::runtime
