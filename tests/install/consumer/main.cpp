// Serializes an ImuSample with the installed message library, reads it back and prints it.
#include <edgeflight/msgs/ImuSamplePubSubTypes.h>

#include <cstdio>

int main() {
  edgeflight::msg::ImuSample sent;
  sent.stamp_ns(1'234'567'890'123ULL);
  sent.seq(42);
  sent.gyro_rad_s({0.125, -0.5, 2.0});
  sent.accel_m_s2({0.0, 0.0, -9.81});
  sent.accel_valid(true);

  edgeflight::msg::ImuSamplePubSubType type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.getSerializedSizeProvider(&sent)());
  if (!type.serialize(&sent, &payload)) {
    std::fprintf(stderr, "consumer: serialize failed\n");
    return 1;
  }
  edgeflight::msg::ImuSample received;
  if (!type.deserialize(&payload, &received)) {
    std::fprintf(stderr, "consumer: deserialize failed\n");
    return 1;
  }
  std::printf("ImuSample %u bytes: stamp_ns=%llu seq=%u gyro_z=%.3f accel_z=%.2f accel_valid=%d equal=%d\n",
              payload.length, static_cast<unsigned long long>(received.stamp_ns()), received.seq(),
              received.gyro_rad_s()[2], received.accel_m_s2()[2], received.accel_valid() ? 1 : 0,
              received == sent ? 1 : 0);
  return received == sent ? 0 : 1;
}
