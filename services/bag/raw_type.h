#pragma once
// A Fast DDS type that carries any topic's serialized payload as opaque bytes, registered under
// the real type's name: the recorder receives samples without compiling in their types, and the
// player writes them back byte for byte (typed subscribers receive them as usual).

#include <cstdint>
#include <string>
#include <vector>

#include <fastdds/dds/topic/TopicDataType.hpp>

namespace stork::bag {

/// One sample: the serialized payload including its 4-byte encapsulation header.
struct RawSample {
  std::vector<std::uint8_t> bytes;
};

class RawPubSubType : public eprosima::fastdds::dds::TopicDataType {
 public:
  /// `type_name`: the DDS type name as discovered (e.g. "stork::msg::SensorData").
  /// `keyed`: the topic is WITH_KEY (instances come from inline QoS; the key is not computed).
  RawPubSubType(const std::string& type_name, bool keyed);

  bool serialize(void* data, eprosima::fastrtps::rtps::SerializedPayload_t* payload) override;
  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data) override;
  std::function<uint32_t()> getSerializedSizeProvider(void* data) override;
  void* createData() override;
  void deleteData(void* data) override;
  bool getKey(void* data, eprosima::fastrtps::rtps::InstanceHandle_t* handle,
              bool force_md5) override;
};

}  // namespace stork::bag
