#pragma once
// What bag_load_publisher puts into each sample and bag_load_check expects back: every message's
// header.tick is its write index k on its topic (0, 1, 2, ...) and header.stamp_ns a seeded hash of
// (seed, topic, k), so a recorded payload that belongs to another sample, another topic or another
// run is told apart from the right one. Both sit at fixed places in every Stork type's CDR payload
// (MsgHeader is each type's first member): tick at bytes 4..11, stamp_ns at 12..19, after the
// 4-byte encapsulation header.

#include <array>
#include <cstdint>
#include <cstring>

namespace stork::bagload {

/// The topics the load publisher writes, in its order (index = the `topic` argument of Stamp).
inline constexpr std::array<const char*, 8> kLoadTopics = {
    "stork/sensor_data",   "stork/ground_truth",    "stork/robot_state", "stork/swing_plan",
    "stork/joint_command", "stork/wbc_diagnostics", "stork/disturbance", "stork/disturbance_report"};

/// splitmix64 of (seed, topic, k): the expected header.stamp_ns of write k on topic `topic`.
inline std::int64_t Stamp(std::uint64_t seed, std::uint32_t topic, std::uint64_t k) {
  std::uint64_t z = seed + 0x9e3779b97f4a7c15ULL * (k + 1) + (static_cast<std::uint64_t>(topic) << 56);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  z ^= z >> 31;
  return static_cast<std::int64_t>(z >> 1);  // non-negative
}

/// header.tick and header.stamp_ns of a serialized payload (false if it is too short).
inline bool PayloadHeader(const std::uint8_t* data, std::size_t size, std::uint64_t* tick,
                          std::int64_t* stamp_ns) {
  if (size < 20) return false;
  std::memcpy(tick, data + 4, 8);
  std::memcpy(stamp_ns, data + 12, 8);
  return true;
}

}  // namespace stork::bagload
