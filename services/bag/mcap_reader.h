#pragma once
// MCAP reader. Every length and offset read from the file is checked against the file before use,
// CRCs are verified where the writer gave one, and any damage (truncation, a bad CRC, a length
// pointing outside the file, a corrupt chunk) raises McapError with the byte offset: never a crash
// and never an unbounded allocation.
//
//  - Scan(): streaming read of the data section in file order (records inside chunks included).
//  - ReadSummary() + ReadMessages(): indexed read through the footer, the summary's chunk indexes
//    and the Message Index records after each chunk, in log-time order.

#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "mcap_types.h"

namespace stork::bag {

/// What the summary section holds (empty if the file has none).
struct Summary {
  std::map<std::uint16_t, Schema> schemas;
  std::map<std::uint16_t, Channel> channels;
  std::optional<Statistics> statistics;
  std::vector<ChunkIndex> chunk_indexes;
  std::vector<MetadataIndex> metadata_indexes;
  std::vector<SummaryOffset> summary_offsets;
};

/// Callbacks of the streaming read; any may be empty.
struct ScanVisitor {
  std::function<void(const Schema&)> schema;
  std::function<void(const Channel&)> channel;
  std::function<void(const Message&)> message;
  /// A chunk record that was read, decompressed and CRC-checked: its offset, whole record length
  /// and header; called before the chunk's messages.
  std::function<void(std::uint64_t offset, std::uint64_t length, const ChunkHeader&)> chunk;
  /// Called after all messages of a chunk were delivered.
  std::function<void(std::uint64_t offset)> chunk_end;
  std::function<void(const MessageIndex&)> message_index;
  std::function<void(const Metadata&, std::uint64_t offset, std::uint64_t length)> metadata;
};

struct ReadOptions {
  std::uint64_t start_time = 0;                          ///< log_time >= start_time
  std::uint64_t end_time = UINT64_MAX;                   ///< log_time <= end_time
  std::optional<std::set<std::uint16_t>> channel_ids;   ///< all channels if unset
};

class McapReader {
 public:
  /// Opens `path` and checks the leading magic and the Header. Throws McapError.
  explicit McapReader(const std::string& path);
  /// Reads from memory (tests, fuzzing).
  explicit McapReader(Bytes bytes);
  ~McapReader();
  McapReader(const McapReader&) = delete;
  McapReader& operator=(const McapReader&) = delete;

  std::uint64_t size() const { return size_; }
  const Header& header() const { return header_; }

  /// Reads footer and summary (checks the trailing magic, the footer and the summary CRC).
  /// Returns false if the file is complete but has no summary section. Throws McapError if the
  /// end of the file is not a valid footer (e.g. truncated) or the summary is damaged.
  bool ReadSummary();
  const Summary& summary() const { return summary_; }
  /// The Footer read by ReadSummary().
  const Footer& footer() const { return footer_; }

  /// Streams the data section. Stops after the Data End record (whose CRC is checked) and returns
  /// the offset just past it. Throws McapError on damage or truncation; everything before the
  /// damaged record has been delivered by then. `stop_offset` (if set) receives the offset of the
  /// first byte not consumed, also when throwing.
  std::uint64_t Scan(const ScanVisitor& visitor, std::uint64_t* stop_offset = nullptr);

  /// Indexed read (requires ReadSummary() == true): messages in log-time order (ties in file
  /// order), located through the Message Index records. Checks each index entry against the
  /// message it points to.
  void ReadMessages(const std::function<void(const Message&)>& callback,
                    const ReadOptions& options = {});

  /// The Metadata record a MetadataIndex points to.
  Metadata ReadMetadata(const MetadataIndex& index);

  /// Reads, checks and decompresses the chunk at `chunk_start_offset`; returns its records.
  Bytes ReadChunkRecords(std::uint64_t chunk_start_offset, std::uint64_t chunk_length,
                         ChunkHeader* header = nullptr);

 private:
  struct RawRecord {
    Opcode op;
    Bytes content;
    std::uint64_t offset;  ///< of the opcode byte
    std::uint64_t length;  ///< whole record
  };
  /// Reads the record at `offset`, which must end at or before `limit`.
  RawRecord ReadRecord(std::uint64_t offset, std::uint64_t limit);
  Bytes ReadAt(std::uint64_t offset, std::uint64_t n);

  int fd_ = -1;
  Bytes mem_;
  std::string name_;
  std::uint64_t size_ = 0;
  std::uint64_t data_start_ = 0;  ///< first record after the Header
  Header header_;
  Footer footer_;
  Summary summary_;
  bool have_summary_ = false;
};

/// Iterates the records of decompressed chunk content; calls `fn(op, content, size, offset)`.
/// Throws McapError if a record runs past the end.
void ForEachRecord(const Bytes& records,
                   const std::function<void(Opcode, const std::uint8_t*, std::size_t, std::uint64_t)>& fn,
                   const char* where = "chunk");

}  // namespace stork::bag
