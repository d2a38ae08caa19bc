#pragma once
// `stork-bag info` and `stork-bag export` (pure: no DDS).

#include <cstdint>
#include <map>
#include <ostream>
#include <string>
#include <vector>

namespace stork::bag {

/// Per-channel facts gathered by reading a whole bag.
struct ChannelInfo {
  std::uint16_t id = 0;
  std::string topic;
  std::string type;
  std::string schema_encoding;
  std::uint64_t count = 0;
  std::uint64_t bytes = 0;  ///< message payload bytes
};

struct BagInfo {
  std::uint64_t file_bytes = 0;
  bool has_summary = false;
  std::uint64_t start_ns = 0;
  std::uint64_t end_ns = 0;
  std::uint64_t messages = 0;
  std::uint64_t chunks = 0;
  std::uint64_t compressed_bytes = 0;
  std::uint64_t uncompressed_bytes = 0;
  std::map<std::string, std::uint64_t> chunks_by_compression;  ///< "zstd", "lz4", "none"
  std::vector<ChannelInfo> channels;
  std::map<std::string, std::string> drops;  ///< topic -> "received/sent, lost N" (metadata)
  std::vector<std::string> metadata_names;
};

/// Reads `path` (indexed if it has a summary, else streaming). Throws McapError.
BagInfo ReadBagInfo(const std::string& path);
void PrintBagInfo(const BagInfo& info, const std::string& path, std::ostream& out);

/// Writes DIR/<topic with '/' -> '_'>.csv per channel: log_time_ns, publish_time_ns, sequence,
/// then one column per flattened field, decoded from CDR with the file's own omgidl schema.
/// Channels without a usable schema get log_time_ns, publish_time_ns, sequence, size_bytes.
/// Returns the files written. Throws McapError / std::runtime_error.
std::vector<std::string> ExportCsv(const std::string& path, const std::string& dir,
                                   const std::vector<std::string>& topics, std::ostream& log);

}  // namespace stork::bag
