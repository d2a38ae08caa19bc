#include "raw_type.h"

#include <cstring>

#include <fastdds/rtps/common/SerializedPayload.h>

namespace stork::bag {

namespace {
// Initial payload size the pools reserve; larger samples reallocate (the endpoints use dynamic
// reallocatable history memory).
constexpr std::uint32_t kTypicalSampleSize = 16 * 1024;
}  // namespace

RawPubSubType::RawPubSubType(const std::string& type_name, bool keyed) {
  setName(type_name.c_str());
  m_typeSize = kTypicalSampleSize;
  m_isGetKeyDefined = keyed;
}

bool RawPubSubType::serialize(void* data, eprosima::fastrtps::rtps::SerializedPayload_t* payload) {
  const auto* s = static_cast<const RawSample*>(data);
  if (s->bytes.size() < 4) return false;
  if (payload->max_size < s->bytes.size()) payload->reserve(static_cast<std::uint32_t>(s->bytes.size()));
  std::memcpy(payload->data, s->bytes.data(), s->bytes.size());
  payload->length = static_cast<std::uint32_t>(s->bytes.size());
  // Byte 1 of the encapsulation header: 0x01 little-endian, 0x00 big-endian (CDR_LE / CDR_BE).
  payload->encapsulation = (s->bytes[1] & 1u) != 0 ? CDR_LE : CDR_BE;
  return true;
}

bool RawPubSubType::deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data) {
  auto* s = static_cast<RawSample*>(data);
  s->bytes.assign(payload->data, payload->data + payload->length);
  return true;
}

std::function<uint32_t()> RawPubSubType::getSerializedSizeProvider(void* data) {
  return [data]() { return static_cast<uint32_t>(static_cast<RawSample*>(data)->bytes.size()); };
}

void* RawPubSubType::createData() { return new RawSample(); }

void RawPubSubType::deleteData(void* data) { delete static_cast<RawSample*>(data); }

bool RawPubSubType::getKey(void*, eprosima::fastrtps::rtps::InstanceHandle_t*, bool) {
  return false;  // the key is opaque to us; the instance handle arrives as inline QoS
}

}  // namespace stork::bag
