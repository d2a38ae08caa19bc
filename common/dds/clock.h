#pragma once
// The wall clock of message headers (MsgHeader.sent_ns): CLOCK_MONOTONIC, shared by all processes
// of one machine, so sent_ns of another process can be compared with SteadyNowNs() here.

#include <cstdint>
#include <ctime>

namespace stork::dds {

/// CLOCK_MONOTONIC now [ns].
inline std::int64_t SteadyNowNs() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000LL + ts.tv_nsec;
}

}  // namespace stork::dds
