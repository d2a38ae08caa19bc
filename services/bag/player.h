#pragma once
// `stork-bag play`: republishes a bag's messages with their recorded timing (log_time deltas),
// as raw payloads under the recorded DDS type names, so typed subscribers receive the very bytes
// that were recorded.

#include <atomic>
#include <optional>
#include <string>
#include <vector>

namespace stork::bag {

struct PlayOptions {
  std::string input;
  double rate = 1.0;                 ///< > 0; 2 = twice as fast
  double start_s = 0.0;              ///< seconds from the bag's first message
  std::optional<double> end_s;       ///< seconds from the bag's first message
  std::vector<std::string> topics;   ///< empty: all
  bool loop = false;
  int wait_readers = 0;              ///< wait until every writer has this many matched readers
  double wait_timeout_s = 10.0;
  double delay_s = 0.5;              ///< discovery pause before the first message
  std::string qos_file;
};

/// Returns the exit code (0 ok, 1 error).
int RunPlay(const PlayOptions& options, const std::atomic<bool>& stop);

}  // namespace stork::bag
