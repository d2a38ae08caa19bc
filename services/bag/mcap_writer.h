#pragma once
// MCAP writer: schemas and channels in the data section, messages in compressed chunks each
// followed by its Message Index records, and on Close() a Data End record, a summary section
// (schemas, channels, statistics, chunk indexes, metadata indexes), Summary Offset records and the
// footer. Every completed chunk is on disk (write(2)) before Write() returns after it, so a killed
// writer leaves a file whose complete chunks `RecoverMcap` can salvage.

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "mcap_types.h"

namespace stork::bag {

struct McapWriterOptions {
  Compression compression = Compression::kZstd;
  int zstd_level = 3;                    ///< 1..19; 3 keeps up with recording, 19 for archives
  std::uint64_t chunk_size = 1u << 20;  ///< uncompressed record bytes at which a chunk is closed
  std::string profile;                   ///< Header.profile ("" = no well-known profile)
  std::string library = "stork-bag";     ///< Header.library
};

class McapWriter {
 public:
  /// Creates (truncates) `path` and writes magic and header. Throws McapError if it cannot.
  McapWriter(const std::string& path, McapWriterOptions options = {});
  /// Closes the file if Close() was not called (errors are logged to stderr, not thrown).
  ~McapWriter();
  McapWriter(const McapWriter&) = delete;
  McapWriter& operator=(const McapWriter&) = delete;

  /// Adds a schema (an identical one is reused); returns its id (>= 1).
  std::uint16_t AddSchema(const std::string& name, const std::string& encoding, const Bytes& data);
  /// Adds a channel; schema_id 0 = no schema. Returns its id.
  std::uint16_t AddChannel(const std::string& topic, const std::string& message_encoding,
                           std::uint16_t schema_id, const StringMap& metadata = {});
  /// Appends a message to the current chunk; closes the chunk when it reaches chunk_size.
  void Write(std::uint16_t channel_id, std::uint32_t sequence, std::uint64_t log_time,
             std::uint64_t publish_time, const std::uint8_t* data, std::size_t size);
  void Write(const Message& m) {
    Write(m.channel_id, m.sequence, m.log_time, m.publish_time, m.data.data(), m.data.size());
  }
  /// Writes a Metadata record into the data section (indexed in the summary).
  void AddMetadata(const Metadata& metadata);
  /// Closes the current chunk now (no-op if empty): bounds what a kill can lose.
  void FlushChunk();
  /// Flushes the chunk and writes data end, summary, summary offsets, footer and magic.
  void Close();

  bool closed() const { return fd_ < 0; }
  std::uint64_t message_count() const { return stats_.message_count; }
  std::uint64_t file_size() const { return offset_; }
  /// Log time of the first message of the open chunk (0 if the chunk is empty).
  std::uint64_t open_chunk_start_time() const { return chunk_messages_ == 0 ? 0 : chunk_start_; }
  const std::string& path() const { return path_; }

 private:
  void WriteOut(const Bytes& bytes, bool data_section);

  std::string path_;
  McapWriterOptions options_;
  int fd_ = -1;
  bool failed_ = false;  ///< a write failed: the file ends mid-record, Close() only closes it
  std::uint64_t offset_ = 0;
  std::uint32_t data_crc_;
  std::vector<Schema> schemas_;
  std::vector<Channel> channels_;
  std::vector<ChunkIndex> chunk_indexes_;
  std::vector<MetadataIndex> metadata_indexes_;
  Statistics stats_;
  // The open chunk.
  Bytes chunk_;
  std::uint64_t chunk_messages_ = 0;
  std::uint64_t chunk_start_ = 0;
  std::uint64_t chunk_end_ = 0;
  std::map<std::uint16_t, MessageIndex> chunk_index_;
};

}  // namespace stork::bag
