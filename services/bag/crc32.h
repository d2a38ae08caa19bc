#pragma once
// CRC-32 (IEEE 802.3, reflected polynomial 0xEDB88320), the checksum MCAP uses for chunks, the data
// section and the summary.

#include <cstddef>
#include <cstdint>

namespace stork::bag {

/// Running CRC: start with kCrc32Init, feed bytes with Crc32Update, finish with Crc32Final.
inline constexpr std::uint32_t kCrc32Init = 0xFFFFFFFFu;
std::uint32_t Crc32Update(std::uint32_t state, const void* data, std::size_t size);
inline std::uint32_t Crc32Final(std::uint32_t state) { return state ^ 0xFFFFFFFFu; }

/// CRC-32 of one buffer.
inline std::uint32_t Crc32(const void* data, std::size_t size) {
  return Crc32Final(Crc32Update(kCrc32Init, data, size));
}

}  // namespace stork::bag
