#include "mcap_types.h"

#include <cstring>
#include <limits>

namespace stork::bag {

const char* CompressionName(Compression c) {
  switch (c) {
    case Compression::kZstd:
      return "zstd";
    case Compression::kLz4:
      return "lz4";
    case Compression::kNone:
      break;
  }
  return "";
}

Compression ParseCompression(const std::string& name) {
  if (name == "zstd") return Compression::kZstd;
  if (name == "lz4") return Compression::kLz4;
  if (name == "none" || name.empty()) return Compression::kNone;
  throw std::invalid_argument("unknown compression '" + name + "' (expected zstd, lz4 or none)");
}

// ---- ByteWriter ---------------------------------------------------------------------------------

void ByteWriter::Raw(const void* data, std::size_t size) {
  const auto* p = static_cast<const std::uint8_t*>(data);
  out_.insert(out_.end(), p, p + size);
}

void ByteWriter::Str(const std::string& s) {
  U32(static_cast<std::uint32_t>(s.size()));
  Raw(s.data(), s.size());
}

void ByteWriter::Map(const StringMap& m) {
  const std::size_t at = BeginBlock32();
  for (const auto& [k, v] : m) {
    Str(k);
    Str(v);
  }
  EndBlock32(at);
}

std::size_t ByteWriter::BeginBlock32() {
  const std::size_t at = out_.size();
  U32(0);
  return at;
}

void ByteWriter::EndBlock32(std::size_t at) {
  const auto n = static_cast<std::uint32_t>(out_.size() - at - 4);
  for (int i = 0; i < 4; ++i) out_[at + i] = static_cast<std::uint8_t>(n >> (8 * i));
}

std::size_t ByteWriter::BeginRecord(Opcode op) {
  U8(static_cast<std::uint8_t>(op));
  const std::size_t at = out_.size();
  U64(0);
  return at;
}

void ByteWriter::EndRecord(std::size_t at) {
  const std::uint64_t n = out_.size() - at - 8;
  for (int i = 0; i < 8; ++i) out_[at + i] = static_cast<std::uint8_t>(n >> (8 * i));
}

// ---- ByteReader ---------------------------------------------------------------------------------

void ByteReader::Fail(const std::string& why) const {
  throw McapError(std::string(what_) + ": " + why);
}

std::uint8_t ByteReader::U8() {
  if (left() < 1) Fail("record too short");
  return *p_++;
}

std::uint64_t ByteReader::Le(int n) {
  if (left() < static_cast<std::size_t>(n)) Fail("record too short");
  std::uint64_t v = 0;
  for (int i = 0; i < n; ++i) v |= static_cast<std::uint64_t>(p_[i]) << (8 * i);
  p_ += n;
  return v;
}

const std::uint8_t* ByteReader::Take(std::uint64_t n) {
  if (n > left()) Fail("length " + std::to_string(n) + " exceeds the " + std::to_string(left()) +
                       " bytes left");
  const std::uint8_t* p = p_;
  p_ += n;
  return p;
}

std::string ByteReader::Str() {
  const std::uint32_t n = U32();
  const std::uint8_t* p = Take(n);
  return std::string(reinterpret_cast<const char*>(p), n);
}

StringMap ByteReader::Map() {
  const std::uint32_t n = U32();
  ByteReader inner(Take(n), n, what_);
  StringMap m;
  while (inner.left() > 0) {
    std::string k = inner.Str();
    m[std::move(k)] = inner.Str();
  }
  return m;
}

// ---- encoders -----------------------------------------------------------------------------------

namespace {

template <typename Fn>
void Record(Bytes& out, Opcode op, Fn&& body) {
  ByteWriter w(out);
  const std::size_t at = w.BeginRecord(op);
  body(w);
  w.EndRecord(at);
}

void U16U64Map(ByteWriter& w, const std::map<std::uint16_t, std::uint64_t>& m) {
  const std::size_t at = w.BeginBlock32();
  for (const auto& [k, v] : m) {
    w.U16(k);
    w.U64(v);
  }
  w.EndBlock32(at);
}

std::map<std::uint16_t, std::uint64_t> ReadU16U64Map(ByteReader& r, const char* what) {
  const std::uint32_t n = r.U32();
  ByteReader inner(r.Take(n), n, what);
  std::map<std::uint16_t, std::uint64_t> m;
  while (inner.left() > 0) {
    const std::uint16_t k = inner.U16();
    m[k] = inner.U64();
  }
  return m;
}

}  // namespace

void AppendHeader(Bytes& out, const Header& r) {
  Record(out, Opcode::kHeader, [&](ByteWriter& w) {
    w.Str(r.profile);
    w.Str(r.library);
  });
}

void AppendFooter(Bytes& out, const Footer& r) {
  Record(out, Opcode::kFooter, [&](ByteWriter& w) {
    w.U64(r.summary_start);
    w.U64(r.summary_offset_start);
    w.U32(r.summary_crc);
  });
}

void AppendSchema(Bytes& out, const Schema& r) {
  Record(out, Opcode::kSchema, [&](ByteWriter& w) {
    w.U16(r.id);
    w.Str(r.name);
    w.Str(r.encoding);
    w.U32(static_cast<std::uint32_t>(r.data.size()));
    w.Raw(r.data.data(), r.data.size());
  });
}

void AppendChannel(Bytes& out, const Channel& r) {
  Record(out, Opcode::kChannel, [&](ByteWriter& w) {
    w.U16(r.id);
    w.U16(r.schema_id);
    w.Str(r.topic);
    w.Str(r.message_encoding);
    w.Map(r.metadata);
  });
}

void AppendMessage(Bytes& out, std::uint16_t channel_id, std::uint32_t sequence,
                   std::uint64_t log_time, std::uint64_t publish_time, const std::uint8_t* data,
                   std::size_t size) {
  Record(out, Opcode::kMessage, [&](ByteWriter& w) {
    w.U16(channel_id);
    w.U32(sequence);
    w.U64(log_time);
    w.U64(publish_time);
    w.Raw(data, size);
  });
}

void AppendMessage(Bytes& out, const Message& r) {
  AppendMessage(out, r.channel_id, r.sequence, r.log_time, r.publish_time, r.data.data(),
                r.data.size());
}

void AppendChunk(Bytes& out, const ChunkHeader& r, const Bytes& records) {
  Record(out, Opcode::kChunk, [&](ByteWriter& w) {
    w.U64(r.message_start_time);
    w.U64(r.message_end_time);
    w.U64(r.uncompressed_size);
    w.U32(r.uncompressed_crc);
    w.Str(r.compression);
    w.U64(records.size());
    w.Raw(records.data(), records.size());
  });
}

void AppendMessageIndex(Bytes& out, const MessageIndex& r) {
  Record(out, Opcode::kMessageIndex, [&](ByteWriter& w) {
    w.U16(r.channel_id);
    w.U32(static_cast<std::uint32_t>(r.records.size() * 16));
    for (const auto& e : r.records) {
      w.U64(e.log_time);
      w.U64(e.offset);
    }
  });
}

void AppendChunkIndex(Bytes& out, const ChunkIndex& r) {
  Record(out, Opcode::kChunkIndex, [&](ByteWriter& w) {
    w.U64(r.message_start_time);
    w.U64(r.message_end_time);
    w.U64(r.chunk_start_offset);
    w.U64(r.chunk_length);
    U16U64Map(w, r.message_index_offsets);
    w.U64(r.message_index_length);
    w.Str(r.compression);
    w.U64(r.compressed_size);
    w.U64(r.uncompressed_size);
  });
}

void AppendStatistics(Bytes& out, const Statistics& r) {
  Record(out, Opcode::kStatistics, [&](ByteWriter& w) {
    w.U64(r.message_count);
    w.U16(r.schema_count);
    w.U32(r.channel_count);
    w.U32(r.attachment_count);
    w.U32(r.metadata_count);
    w.U32(r.chunk_count);
    w.U64(r.message_start_time);
    w.U64(r.message_end_time);
    U16U64Map(w, r.channel_message_counts);
  });
}

void AppendMetadata(Bytes& out, const Metadata& r) {
  Record(out, Opcode::kMetadata, [&](ByteWriter& w) {
    w.Str(r.name);
    w.Map(r.metadata);
  });
}

void AppendMetadataIndex(Bytes& out, const MetadataIndex& r) {
  Record(out, Opcode::kMetadataIndex, [&](ByteWriter& w) {
    w.U64(r.offset);
    w.U64(r.length);
    w.Str(r.name);
  });
}

void AppendSummaryOffset(Bytes& out, const SummaryOffset& r) {
  Record(out, Opcode::kSummaryOffset, [&](ByteWriter& w) {
    w.U8(r.group_opcode);
    w.U64(r.group_start);
    w.U64(r.group_length);
  });
}

void AppendDataEnd(Bytes& out, std::uint32_t data_section_crc) {
  Record(out, Opcode::kDataEnd, [&](ByteWriter& w) { w.U32(data_section_crc); });
}

// ---- decoders -----------------------------------------------------------------------------------

Header ParseHeader(const std::uint8_t* p, std::size_t n) {
  ByteReader r(p, n, "Header");
  Header h;
  h.profile = r.Str();
  h.library = r.Str();
  return h;
}

Footer ParseFooter(const std::uint8_t* p, std::size_t n) {
  ByteReader r(p, n, "Footer");
  Footer f;
  f.summary_start = r.U64();
  f.summary_offset_start = r.U64();
  f.summary_crc = r.U32();
  return f;
}

Schema ParseSchema(const std::uint8_t* p, std::size_t n) {
  ByteReader r(p, n, "Schema");
  Schema s;
  s.id = r.U16();
  s.name = r.Str();
  s.encoding = r.Str();
  const std::uint32_t len = r.U32();
  const std::uint8_t* d = r.Take(len);
  s.data.assign(d, d + len);
  return s;
}

Channel ParseChannel(const std::uint8_t* p, std::size_t n) {
  ByteReader r(p, n, "Channel");
  Channel c;
  c.id = r.U16();
  c.schema_id = r.U16();
  c.topic = r.Str();
  c.message_encoding = r.Str();
  c.metadata = r.Map();
  return c;
}

Message ParseMessage(const std::uint8_t* p, std::size_t n) {
  ByteReader r(p, n, "Message");
  Message m;
  m.channel_id = r.U16();
  m.sequence = r.U32();
  m.log_time = r.U64();
  m.publish_time = r.U64();
  m.data.assign(r.pos(), r.pos() + r.left());
  return m;
}

ChunkHeader ParseChunk(const std::uint8_t* p, std::size_t n, const std::uint8_t** records) {
  ByteReader r(p, n, "Chunk");
  ChunkHeader c;
  c.message_start_time = r.U64();
  c.message_end_time = r.U64();
  c.uncompressed_size = r.U64();
  c.uncompressed_crc = r.U32();
  c.compression = r.Str();
  c.compressed_size = r.U64();
  *records = r.Take(c.compressed_size);
  return c;
}

MessageIndex ParseMessageIndex(const std::uint8_t* p, std::size_t n) {
  ByteReader r(p, n, "MessageIndex");
  MessageIndex m;
  m.channel_id = r.U16();
  const std::uint32_t len = r.U32();
  if (len % 16 != 0) r.Fail("array length " + std::to_string(len) + " is not a multiple of 16");
  ByteReader inner(r.Take(len), len, "MessageIndex");
  m.records.reserve(len / 16);
  while (inner.left() > 0) {
    MessageIndexEntry e;
    e.log_time = inner.U64();
    e.offset = inner.U64();
    m.records.push_back(e);
  }
  return m;
}

ChunkIndex ParseChunkIndex(const std::uint8_t* p, std::size_t n) {
  ByteReader r(p, n, "ChunkIndex");
  ChunkIndex c;
  c.message_start_time = r.U64();
  c.message_end_time = r.U64();
  c.chunk_start_offset = r.U64();
  c.chunk_length = r.U64();
  c.message_index_offsets = ReadU16U64Map(r, "ChunkIndex");
  c.message_index_length = r.U64();
  c.compression = r.Str();
  c.compressed_size = r.U64();
  c.uncompressed_size = r.U64();
  return c;
}

Statistics ParseStatistics(const std::uint8_t* p, std::size_t n) {
  ByteReader r(p, n, "Statistics");
  Statistics s;
  s.message_count = r.U64();
  s.schema_count = r.U16();
  s.channel_count = r.U32();
  s.attachment_count = r.U32();
  s.metadata_count = r.U32();
  s.chunk_count = r.U32();
  s.message_start_time = r.U64();
  s.message_end_time = r.U64();
  s.channel_message_counts = ReadU16U64Map(r, "Statistics");
  return s;
}

Metadata ParseMetadata(const std::uint8_t* p, std::size_t n) {
  ByteReader r(p, n, "Metadata");
  Metadata m;
  m.name = r.Str();
  m.metadata = r.Map();
  return m;
}

MetadataIndex ParseMetadataIndex(const std::uint8_t* p, std::size_t n) {
  ByteReader r(p, n, "MetadataIndex");
  MetadataIndex m;
  m.offset = r.U64();
  m.length = r.U64();
  m.name = r.Str();
  return m;
}

SummaryOffset ParseSummaryOffset(const std::uint8_t* p, std::size_t n) {
  ByteReader r(p, n, "SummaryOffset");
  SummaryOffset s;
  s.group_opcode = r.U8();
  s.group_start = r.U64();
  s.group_length = r.U64();
  return s;
}

std::uint32_t ParseDataEnd(const std::uint8_t* p, std::size_t n) {
  ByteReader r(p, n, "DataEnd");
  return r.U32();
}

}  // namespace stork::bag
