#pragma once
// MCAP records (https://mcap.dev/spec, major version 0) as plain structs, and the byte-level
// encoding shared by the writer and the reader. Little-endian integers; String = uint32 length +
// UTF-8; Map and Array = uint32 byte length + entries; Timestamp = uint64 ns.

#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace stork::bag {

using Bytes = std::vector<std::uint8_t>;
using StringMap = std::map<std::string, std::string>;

/// The 8 magic bytes at both ends of an MCAP file: 0x89 "MCAP" '0' "\r\n".
inline constexpr std::uint8_t kMcapMagic[8] = {0x89, 'M', 'C', 'A', 'P', 0x30, '\r', '\n'};

enum class Opcode : std::uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kMessageIndex = 0x07,
  kChunkIndex = 0x08,
  kAttachment = 0x09,
  kAttachmentIndex = 0x0A,
  kStatistics = 0x0B,
  kMetadata = 0x0C,
  kMetadataIndex = 0x0D,
  kSummaryOffset = 0x0E,
  kDataEnd = 0x0F,
};

/// Chunk compression. Names in the file: "zstd", "lz4" (LZ4 frame format), "" (none).
enum class Compression { kNone, kZstd, kLz4 };
const char* CompressionName(Compression c);
/// "zstd", "lz4", "none" or "" -> Compression; throws std::invalid_argument otherwise.
Compression ParseCompression(const std::string& name);

/// A malformed, damaged or truncated file, or an I/O failure. `what()` says where.
class McapError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct Header {
  std::string profile;
  std::string library;
};

struct Footer {
  std::uint64_t summary_start = 0;
  std::uint64_t summary_offset_start = 0;
  std::uint32_t summary_crc = 0;
};

struct Schema {
  std::uint16_t id = 0;
  std::string name;
  std::string encoding;  ///< "omgidl" for Stork's types, "" when the type is unknown
  Bytes data;
};

struct Channel {
  std::uint16_t id = 0;
  std::uint16_t schema_id = 0;
  std::string topic;
  std::string message_encoding;  ///< "cdr"
  StringMap metadata;
};

struct Message {
  std::uint16_t channel_id = 0;
  std::uint32_t sequence = 0;
  std::uint64_t log_time = 0;
  std::uint64_t publish_time = 0;
  Bytes data;
};

struct ChunkHeader {
  std::uint64_t message_start_time = 0;
  std::uint64_t message_end_time = 0;
  std::uint64_t uncompressed_size = 0;
  std::uint32_t uncompressed_crc = 0;
  std::string compression;
  std::uint64_t compressed_size = 0;
};

struct MessageIndexEntry {
  std::uint64_t log_time = 0;
  std::uint64_t offset = 0;  ///< from the start of the uncompressed chunk records
};

struct MessageIndex {
  std::uint16_t channel_id = 0;
  std::vector<MessageIndexEntry> records;
};

struct ChunkIndex {
  std::uint64_t message_start_time = 0;
  std::uint64_t message_end_time = 0;
  std::uint64_t chunk_start_offset = 0;
  std::uint64_t chunk_length = 0;  ///< whole record incl. opcode and length
  std::map<std::uint16_t, std::uint64_t> message_index_offsets;
  std::uint64_t message_index_length = 0;
  std::string compression;
  std::uint64_t compressed_size = 0;
  std::uint64_t uncompressed_size = 0;
};

struct Statistics {
  std::uint64_t message_count = 0;
  std::uint16_t schema_count = 0;
  std::uint32_t channel_count = 0;
  std::uint32_t attachment_count = 0;
  std::uint32_t metadata_count = 0;
  std::uint32_t chunk_count = 0;
  std::uint64_t message_start_time = 0;
  std::uint64_t message_end_time = 0;
  std::map<std::uint16_t, std::uint64_t> channel_message_counts;
};

struct Metadata {
  std::string name;
  StringMap metadata;
};

struct MetadataIndex {
  std::uint64_t offset = 0;
  std::uint64_t length = 0;
  std::string name;
};

struct SummaryOffset {
  std::uint8_t group_opcode = 0;
  std::uint64_t group_start = 0;
  std::uint64_t group_length = 0;
};

/// Appends MCAP-encoded values to a byte buffer.
class ByteWriter {
 public:
  explicit ByteWriter(Bytes& out) : out_(out) {}
  void U8(std::uint8_t v) { out_.push_back(v); }
  void U16(std::uint16_t v) { Le(v, 2); }
  void U32(std::uint32_t v) { Le(v, 4); }
  void U64(std::uint64_t v) { Le(v, 8); }
  void Raw(const void* data, std::size_t size);
  void Str(const std::string& s);
  void Map(const StringMap& m);
  /// Begins a uint32 byte-length-prefixed block; EndBlock32 fills in the length.
  std::size_t BeginBlock32();
  void EndBlock32(std::size_t at);
  /// Begins a record (opcode + uint64 length); EndRecord fills in the length.
  std::size_t BeginRecord(Opcode op);
  void EndRecord(std::size_t at);

 private:
  void Le(std::uint64_t v, int n) {
    for (int i = 0; i < n; ++i) out_.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
  }
  Bytes& out_;
};

/// Reads MCAP-encoded values from a byte range, bounds-checked: every read past the end throws
/// McapError naming `what` (the record being parsed).
class ByteReader {
 public:
  ByteReader(const std::uint8_t* data, std::size_t size, const char* what)
      : p_(data), end_(data + size), what_(what) {}
  std::uint8_t U8();
  std::uint16_t U16() { return static_cast<std::uint16_t>(Le(2)); }
  std::uint32_t U32() { return static_cast<std::uint32_t>(Le(4)); }
  std::uint64_t U64() { return Le(8); }
  std::string Str();
  StringMap Map();
  /// The next `n` bytes (checked against what is left).
  const std::uint8_t* Take(std::uint64_t n);
  std::size_t left() const { return static_cast<std::size_t>(end_ - p_); }
  const std::uint8_t* pos() const { return p_; }
  [[noreturn]] void Fail(const std::string& why) const;

 private:
  std::uint64_t Le(int n);
  const std::uint8_t* p_;
  const std::uint8_t* end_;
  const char* what_;
};

/// Record encoders (the content only, wrapped into opcode + length by AppendRecord).
void AppendHeader(Bytes& out, const Header& r);
void AppendFooter(Bytes& out, const Footer& r);
void AppendSchema(Bytes& out, const Schema& r);
void AppendChannel(Bytes& out, const Channel& r);
void AppendMessage(Bytes& out, const Message& r);
void AppendMessage(Bytes& out, std::uint16_t channel_id, std::uint32_t sequence,
                   std::uint64_t log_time, std::uint64_t publish_time, const std::uint8_t* data,
                   std::size_t size);
void AppendChunk(Bytes& out, const ChunkHeader& r, const Bytes& records);
void AppendMessageIndex(Bytes& out, const MessageIndex& r);
void AppendChunkIndex(Bytes& out, const ChunkIndex& r);
void AppendStatistics(Bytes& out, const Statistics& r);
void AppendMetadata(Bytes& out, const Metadata& r);
void AppendMetadataIndex(Bytes& out, const MetadataIndex& r);
void AppendSummaryOffset(Bytes& out, const SummaryOffset& r);
void AppendDataEnd(Bytes& out, std::uint32_t data_section_crc);

/// Record decoders over a record's content bytes. Unknown trailing fields are ignored (the spec
/// lets records grow); missing fields throw McapError.
Header ParseHeader(const std::uint8_t* p, std::size_t n);
Footer ParseFooter(const std::uint8_t* p, std::size_t n);
Schema ParseSchema(const std::uint8_t* p, std::size_t n);
Channel ParseChannel(const std::uint8_t* p, std::size_t n);
Message ParseMessage(const std::uint8_t* p, std::size_t n);
/// Chunk header fields; `records` points into the content (compressed_size bytes).
ChunkHeader ParseChunk(const std::uint8_t* p, std::size_t n, const std::uint8_t** records);
MessageIndex ParseMessageIndex(const std::uint8_t* p, std::size_t n);
ChunkIndex ParseChunkIndex(const std::uint8_t* p, std::size_t n);
Statistics ParseStatistics(const std::uint8_t* p, std::size_t n);
Metadata ParseMetadata(const std::uint8_t* p, std::size_t n);
MetadataIndex ParseMetadataIndex(const std::uint8_t* p, std::size_t n);
SummaryOffset ParseSummaryOffset(const std::uint8_t* p, std::size_t n);
std::uint32_t ParseDataEnd(const std::uint8_t* p, std::size_t n);

}  // namespace stork::bag
