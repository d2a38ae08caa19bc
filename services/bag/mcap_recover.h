#pragma once
// Salvage of an MCAP file whose writer died (no summary, maybe a cut-off chunk): keeps every
// schema, channel and metadata record and every complete, CRC-valid chunk up to the first damaged
// or missing byte, and writes them as a proper file (chunks, indexes, summary, footer).

#include <cstdint>
#include <optional>
#include <string>

#include "mcap_types.h"

namespace stork::bag {

struct RecoverResult {
  std::uint64_t chunks = 0;        ///< complete chunks salvaged
  std::uint64_t messages = 0;      ///< messages written to the output
  std::uint64_t channels = 0;
  std::uint64_t schemas = 0;
  std::uint64_t metadata = 0;
  std::uint64_t good_bytes = 0;    ///< input bytes before the first unusable record
  std::uint64_t input_bytes = 0;
  bool complete = false;           ///< the input had its Data End record (nothing was lost)
  std::string stop_reason;         ///< why reading stopped ("" if complete)
};

/// Reads `input`, writes `output` (must differ). `compression`: that of the output's chunks
/// (default: the first salvaged chunk's). Throws McapError only if `input` is not an MCAP file at
/// all (bad magic/header) or `output` cannot be written.
RecoverResult RecoverMcap(const std::string& input, const std::string& output,
                          std::optional<Compression> compression = std::nullopt);

}  // namespace stork::bag
