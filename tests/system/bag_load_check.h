#pragma once
// The "nothing lost" check of a load recording (docs/bag.md "Load test"): reads the MCAP file with
// Stork's own reader and compares every topic against what bag_load_publisher reports its DDS
// writer wrote (sample identities: writer GUID, first and last sequence number, count). A topic
// passes when the file holds each of the writer's sequence numbers exactly once (no gap, no
// duplicate, nothing outside the writer's range), every payload is the one written with that
// number (header.tick = its write index, header.stamp_ns = the seeded hash), the recorder's own
// accounting agrees (stork.recording: received = written, lost 0, SampleLostStatus 0, nothing
// before start, one writer), the channel's reliability is the writer's, and a reliable writer saw
// every sample acknowledged before the publisher ended.

#include <cstdint>
#include <iosfwd>
#include <string>
#include <utility>
#include <vector>

namespace stork::bagload {

/// One "topic ..." line of the publisher's report.
struct WrittenTopic {
  std::string topic;
  std::uint64_t written = 0;
  std::uint64_t first_seq = 0;
  std::uint64_t last_seq = 0;
  std::uint64_t seq_jumps = 0;
  std::uint64_t failures = 0;
  std::string reliability;  ///< "reliable" or "best_effort"
  std::string guid;
  bool acked = true;  ///< reliable writers: every sample acknowledged before the publisher ended
};

struct PublisherReport {
  std::vector<WrittenTopic> topics;
  std::uint64_t ticks = 0;
  double elapsed_s = 0.0;
  std::uint64_t late_ticks = 0;
  double max_late_ms = 0.0;
  std::uint64_t seed = 0;
  std::string mode;
};

/// Parses the publisher's stdout/report file. Throws std::runtime_error on a malformed line or if
/// no topic line is present.
PublisherReport ParsePublisherReport(const std::string& text);

struct TopicCheck {
  std::string topic;
  std::string reliability;           ///< the writer's (publisher report)
  std::string channel_reliability;   ///< what the recorder's channel metadata says
  std::uint64_t written = 0;         ///< what the writer wrote
  std::uint64_t recorded = 0;        ///< messages on the channel in the file
  std::uint64_t missing = 0;         ///< writer sequence numbers not in the file
  std::uint64_t duplicates = 0;      ///< file messages whose sequence number was already seen
  std::uint64_t out_of_range = 0;    ///< file messages with a number the writer did not write
  std::uint64_t bad_payload = 0;     ///< tick/stamp not the ones written under that number
  std::uint64_t out_of_order = 0;    ///< sequence number lower than its predecessor's (log-time order)
  std::uint64_t payload_bytes = 0;   ///< sum of message data sizes
  /// The first (up to 10) runs of missing write indices k (sequence number - first), [from, to].
  std::vector<std::pair<std::uint64_t, std::uint64_t>> gaps;
  // The recorder's stork.recording metadata for this topic.
  std::uint64_t rec_received = 0, rec_lost = 0, rec_sample_lost_status = 0, rec_before_start = 0,
                rec_writers = 0;
  bool have_recording_metadata = false;
  bool ok = false;
};

struct LoadCheck {
  std::vector<TopicCheck> topics;
  std::uint64_t file_bytes = 0;
  std::uint64_t messages = 0;        ///< all messages in the file
  std::uint64_t written = 0;         ///< sum over topics
  bool ok = false;                   ///< every topic ok and the publisher reported no failure
  std::vector<std::string> problems; ///< one sentence per failed condition
};

/// Reads `mcap_path` (summary, data-section CRC, indexed read) and checks it against `report`.
/// Throws McapError if the file is damaged or not closed.
LoadCheck CheckLoadRecording(const std::string& mcap_path, const PublisherReport& report);

/// A fixed-width table, one row per topic, then the problems (if any).
void PrintLoadCheck(const LoadCheck& check, std::ostream& out);
/// The same as a JSON object (for results/bagload/summary.json).
std::string LoadCheckJson(const LoadCheck& check);

}  // namespace stork::bagload
