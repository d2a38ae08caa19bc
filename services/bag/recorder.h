#pragma once
// `stork-bag record`: discovers writers on the domain, creates a raw reader per topic (outside the
// discovery callback), and writes every sample to MCAP. Drop accounting from the writers'
// sequence numbers goes into the file's "stork.recording" metadata record.

#include <atomic>
#include <cstdint>
#include <string>
#include <vector>

#include "mcap_types.h"

namespace stork::bag {

struct RecordOptions {
  std::string output;                 ///< MCAP file to write
  std::vector<std::string> topics;    ///< record only these (empty: every discovered topic)
  Compression compression = Compression::kZstd;
  double duration_s = 0.0;            ///< stop after this long (0: until stopped)
  std::uint64_t chunk_size = 1u << 20;
  double chunk_max_age_s = 0.5;       ///< close a chunk at least this often (bounds loss on a kill)
  std::string qos_file;               ///< empty: stork_dds's ResolveQosFile()
};

/// Records until `stop` is set or the duration passed. Prints the per-topic counts at the end.
/// Returns the process exit code (0 ok, 1 on a write or DDS error).
int RunRecord(const RecordOptions& options, const std::atomic<bool>& stop);

}  // namespace stork::bag
