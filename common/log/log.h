#pragma once
// Process-wide logging on spdlog: one logger per process, named after it, to stderr and optionally
// to a file (the run folder of `deploy/stork up`).

#include <memory>
#include <string>

#include <spdlog/spdlog.h>

namespace stork::log {

/// Sets up the default logger for this process. level: trace, debug, info, warn, error.
/// file: optional log file (appended); empty for stderr only. Throws std::invalid_argument on an
/// unknown level.
void Init(const std::string& process_name, const std::string& level = "info",
          const std::string& file = "");

}  // namespace stork::log
