#pragma once
// The "stork.recording" Metadata record: per-topic drop accounting from the DDS writers' sequence
// numbers. Keys: "<topic>.received", "<topic>.sent", "<topic>.lost", "<topic>.before_start",
// "<topic>.writers", "<topic>.sample_lost_status", plus "start_ns", "end_ns", "topics".

#include <cstdint>
#include <map>
#include <string>

#include "mcap_types.h"

namespace stork::bag {

inline constexpr const char* kRecordingMetadataName = "stork.recording";

struct TopicCounts {
  std::uint64_t received = 0;      ///< samples taken by the recorder (= messages in the file)
  std::uint64_t sent = 0;          ///< per writer: last - first sequence number seen + 1, summed
  std::uint64_t lost = 0;          ///< sent - received: sequence gaps
  std::uint64_t before_start = 0;  ///< per writer: first sequence number seen - 1 (sent before the
                                   ///< recorder matched it), summed
  std::uint64_t writers = 0;       ///< distinct writer GUIDs seen
  std::uint64_t sample_lost_status = 0;  ///< DDS SampleLostStatus.total_count
};

Metadata MakeRecordingMetadata(const std::map<std::string, TopicCounts>& counts,
                               std::uint64_t start_ns, std::uint64_t end_ns);
/// Inverse of MakeRecordingMetadata (missing or bad numbers read as 0).
std::map<std::string, TopicCounts> ParseRecordingMetadata(const Metadata& m);

}  // namespace stork::bag
