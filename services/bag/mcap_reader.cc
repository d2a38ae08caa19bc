#include "mcap_reader.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <queue>

#include "crc32.h"
#include "mcap_compression.h"

namespace stork::bag {
namespace {

constexpr std::uint64_t kRecordPrefix = 1 + 8;             // opcode + uint64 length
constexpr std::uint64_t kFooterRecord = kRecordPrefix + 20;  // footer content is 8 + 8 + 4

std::string At(std::uint64_t offset) { return " at byte " + std::to_string(offset); }

std::uint64_t LoadU64(const std::uint8_t* p) {
  std::uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v |= static_cast<std::uint64_t>(p[i]) << (8 * i);
  return v;
}

}  // namespace

void ForEachRecord(const Bytes& records,
                   const std::function<void(Opcode, const std::uint8_t*, std::size_t, std::uint64_t)>& fn,
                   const char* where) {
  std::uint64_t pos = 0;
  const std::uint64_t n = records.size();
  while (pos < n) {
    if (n - pos < kRecordPrefix) {
      throw McapError(std::string(where) + ": record header cut off at offset " + std::to_string(pos));
    }
    const auto op = static_cast<Opcode>(records[pos]);
    const std::uint64_t len = LoadU64(records.data() + pos + 1);
    if (len > n - pos - kRecordPrefix) {
      throw McapError(std::string(where) + ": record length " + std::to_string(len) +
                      " at offset " + std::to_string(pos) + " runs past the end (" +
                      std::to_string(n) + " bytes)");
    }
    fn(op, records.data() + pos + kRecordPrefix, static_cast<std::size_t>(len), pos);
    pos += kRecordPrefix + len;
  }
}

McapReader::McapReader(const std::string& path) : name_(path) {
  fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd_ < 0) throw McapError("cannot open " + path + ": " + std::strerror(errno));
  struct stat st {};
  if (::fstat(fd_, &st) != 0) {
    const int err = errno;
    ::close(fd_);
    throw McapError("cannot stat " + path + ": " + std::strerror(err));
  }
  size_ = static_cast<std::uint64_t>(st.st_size);
  try {
    const Bytes magic = ReadAt(0, 8);
    if (!std::equal(magic.begin(), magic.end(), kMcapMagic)) {
      throw McapError(name_ + ": not an MCAP file (bad magic)");
    }
    const RawRecord h = ReadRecord(8, size_);
    if (h.op != Opcode::kHeader) throw McapError(name_ + ": first record is not a Header");
    header_ = ParseHeader(h.content.data(), h.content.size());
    data_start_ = 8 + h.length;
  } catch (...) {
    ::close(fd_);
    throw;
  }
}

McapReader::McapReader(Bytes bytes) : mem_(std::move(bytes)), name_("<memory>") {
  size_ = mem_.size();
  const Bytes magic = ReadAt(0, 8);
  if (!std::equal(magic.begin(), magic.end(), kMcapMagic)) {
    throw McapError(name_ + ": not an MCAP file (bad magic)");
  }
  const RawRecord h = ReadRecord(8, size_);
  if (h.op != Opcode::kHeader) throw McapError(name_ + ": first record is not a Header");
  header_ = ParseHeader(h.content.data(), h.content.size());
  data_start_ = 8 + h.length;
}

McapReader::~McapReader() {
  if (fd_ >= 0) ::close(fd_);
}

Bytes McapReader::ReadAt(std::uint64_t offset, std::uint64_t n) {
  if (offset > size_ || n > size_ - offset) {
    throw McapError(name_ + ": file truncated: need " + std::to_string(n) + " bytes" + At(offset) +
                    ", file has " + std::to_string(size_));
  }
  if (fd_ < 0) {
    return Bytes(mem_.begin() + static_cast<std::ptrdiff_t>(offset),
                 mem_.begin() + static_cast<std::ptrdiff_t>(offset + n));
  }
  Bytes out(n);
  std::uint64_t done = 0;
  while (done < n) {
    const ssize_t r = ::pread(fd_, out.data() + done, n - done, static_cast<off_t>(offset + done));
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0) {
      throw McapError(name_ + ": read failed" + At(offset + done) + ": " +
                      (r == 0 ? std::string("unexpected end of file") : std::strerror(errno)));
    }
    done += static_cast<std::uint64_t>(r);
  }
  return out;
}

McapReader::RawRecord McapReader::ReadRecord(std::uint64_t offset, std::uint64_t limit) {
  if (offset > limit || limit - offset < kRecordPrefix) {
    throw McapError(name_ + ": file truncated: record header cut off" + At(offset));
  }
  const Bytes prefix = ReadAt(offset, kRecordPrefix);
  const std::uint64_t len = LoadU64(prefix.data() + 1);
  if (len > limit - offset - kRecordPrefix) {
    throw McapError(name_ + ": file truncated or damaged: record (opcode 0x" +
                    [&] {
                      char b[3];
                      std::snprintf(b, sizeof b, "%02x", prefix[0]);
                      return std::string(b);
                    }() +
                    ") of " + std::to_string(len) + " bytes" + At(offset) + " runs past byte " +
                    std::to_string(limit));
  }
  RawRecord r;
  r.op = static_cast<Opcode>(prefix[0]);
  r.offset = offset;
  r.length = kRecordPrefix + len;
  r.content = ReadAt(offset + kRecordPrefix, len);
  return r;
}

bool McapReader::ReadSummary() {
  if (size_ < 8 + kFooterRecord + 8 || size_ - 8 - kFooterRecord < data_start_) {
    throw McapError(name_ + ": file truncated: too short for a footer (" + std::to_string(size_) +
                    " bytes)");
  }
  const Bytes magic = ReadAt(size_ - 8, 8);
  if (!std::equal(magic.begin(), magic.end(), kMcapMagic)) {
    throw McapError(name_ + ": file truncated or not closed: no trailing magic (the writer may have"
                    " been killed; try `stork-bag recover`)");
  }
  const std::uint64_t footer_start = size_ - 8 - kFooterRecord;
  const RawRecord f = ReadRecord(footer_start, size_ - 8);
  if (f.op != Opcode::kFooter || f.length != kFooterRecord) {
    throw McapError(name_ + ": damaged footer" + At(footer_start));
  }
  footer_ = ParseFooter(f.content.data(), f.content.size());
  summary_ = Summary{};
  have_summary_ = false;
  if (footer_.summary_start == 0) return false;
  if (footer_.summary_start < data_start_ || footer_.summary_start > footer_start) {
    throw McapError(name_ + ": footer's summary_start " + std::to_string(footer_.summary_start) +
                    " is outside the file's data");
  }
  if (footer_.summary_offset_start != 0 &&
      (footer_.summary_offset_start < footer_.summary_start ||
       footer_.summary_offset_start > footer_start)) {
    throw McapError(name_ + ": footer's summary_offset_start is outside the summary");
  }
  const Bytes summary = ReadAt(footer_.summary_start, footer_start - footer_.summary_start);
  if (footer_.summary_crc != 0) {
    Bytes footer_prefix = ReadAt(footer_start, kRecordPrefix + 16);
    std::uint32_t crc = Crc32Update(kCrc32Init, summary.data(), summary.size());
    crc = Crc32Final(Crc32Update(crc, footer_prefix.data(), footer_prefix.size()));
    if (crc != footer_.summary_crc) {
      throw McapError(name_ + ": summary CRC mismatch (file damaged)");
    }
  }
  ForEachRecord(
      summary,
      [&](Opcode op, const std::uint8_t* p, std::size_t n, std::uint64_t) {
        switch (op) {
          case Opcode::kSchema: {
            Schema s = ParseSchema(p, n);
            if (s.id != 0) summary_.schemas[s.id] = std::move(s);
            break;
          }
          case Opcode::kChannel: {
            Channel c = ParseChannel(p, n);
            summary_.channels[c.id] = std::move(c);
            break;
          }
          case Opcode::kStatistics:
            summary_.statistics = ParseStatistics(p, n);
            break;
          case Opcode::kChunkIndex:
            summary_.chunk_indexes.push_back(ParseChunkIndex(p, n));
            break;
          case Opcode::kMetadataIndex:
            summary_.metadata_indexes.push_back(ParseMetadataIndex(p, n));
            break;
          case Opcode::kSummaryOffset:
            summary_.summary_offsets.push_back(ParseSummaryOffset(p, n));
            break;
          default:
            break;  // attachment indexes and future records: not used here
        }
      },
      "summary section");
  for (const auto& ci : summary_.chunk_indexes) {
    if (ci.chunk_start_offset < data_start_ || ci.chunk_start_offset > footer_.summary_start ||
        ci.chunk_length > footer_.summary_start - ci.chunk_start_offset) {
      throw McapError(name_ + ": chunk index points outside the data section" +
                      At(ci.chunk_start_offset));
    }
  }
  have_summary_ = true;
  return true;
}

Bytes McapReader::ReadChunkRecords(std::uint64_t chunk_start_offset, std::uint64_t chunk_length,
                                   ChunkHeader* header_out) {
  const RawRecord r = ReadRecord(chunk_start_offset, size_);
  if (r.op != Opcode::kChunk) throw McapError(name_ + ": no Chunk record" + At(chunk_start_offset));
  if (chunk_length != 0 && r.length != chunk_length) {
    throw McapError(name_ + ": chunk length differs from its index" + At(chunk_start_offset));
  }
  const std::uint8_t* records = nullptr;
  const ChunkHeader h = ParseChunk(r.content.data(), r.content.size(), &records);
  Bytes out;
  try {
    out = Decompress(h.compression, records, static_cast<std::size_t>(h.compressed_size),
                     h.uncompressed_size);
  } catch (const McapError& e) {
    throw McapError(name_ + ": " + e.what() + At(chunk_start_offset));
  }
  if (h.uncompressed_crc != 0 && Crc32(out.data(), out.size()) != h.uncompressed_crc) {
    throw McapError(name_ + ": chunk CRC mismatch (damaged chunk)" + At(chunk_start_offset));
  }
  if (header_out != nullptr) *header_out = h;
  return out;
}

std::uint64_t McapReader::Scan(const ScanVisitor& v, std::uint64_t* stop_offset) {
  std::uint64_t pos = data_start_;
  if (stop_offset != nullptr) *stop_offset = pos;
  std::uint32_t crc = kCrc32Init;
  {
    const Bytes head = ReadAt(0, data_start_);
    crc = Crc32Update(crc, head.data(), head.size());
  }
  for (;;) {
    if (pos == size_) {
      throw McapError(name_ + ": file truncated" + At(pos) +
                      ": no Data End record (the writer may have been killed; try `stork-bag "
                      "recover`)");
    }
    RawRecord r = ReadRecord(pos, size_);
    if (r.op == Opcode::kDataEnd) {
      const std::uint32_t want = ParseDataEnd(r.content.data(), r.content.size());
      if (want != 0 && Crc32Final(crc) != want) {
        throw McapError(name_ + ": data section CRC mismatch (file damaged)");
      }
      pos += r.length;
      if (stop_offset != nullptr) *stop_offset = pos;
      return pos;
    }
    switch (r.op) {
      case Opcode::kSchema: {
        const Schema s = ParseSchema(r.content.data(), r.content.size());
        if (s.id != 0 && v.schema) v.schema(s);
        break;
      }
      case Opcode::kChannel:
        if (v.channel) v.channel(ParseChannel(r.content.data(), r.content.size()));
        break;
      case Opcode::kMessage:
        if (v.message) v.message(ParseMessage(r.content.data(), r.content.size()));
        break;
      case Opcode::kChunk: {
        ChunkHeader h;
        const Bytes records = ReadChunkRecords(pos, r.length, &h);
        // Parse the whole chunk before delivering anything: a chunk is salvaged whole or not at all.
        std::vector<Schema> schemas;
        std::vector<Channel> channels;
        std::vector<std::pair<int, std::size_t>> order;  // 0 schema, 1 channel, 2 message
        std::vector<Message> messages;
        ForEachRecord(records, [&](Opcode op, const std::uint8_t* p, std::size_t n, std::uint64_t) {
          if (op == Opcode::kSchema) {
            schemas.push_back(ParseSchema(p, n));
            order.emplace_back(0, schemas.size() - 1);
          } else if (op == Opcode::kChannel) {
            channels.push_back(ParseChannel(p, n));
            order.emplace_back(1, channels.size() - 1);
          } else if (op == Opcode::kMessage) {
            messages.push_back(ParseMessage(p, n));
            order.emplace_back(2, messages.size() - 1);
          }
        });
        if (v.chunk) v.chunk(pos, r.length, h);
        for (const auto& [kind, i] : order) {
          if (kind == 0 && schemas[i].id != 0 && v.schema) v.schema(schemas[i]);
          if (kind == 1 && v.channel) v.channel(channels[i]);
          if (kind == 2 && v.message) v.message(messages[i]);
        }
        if (v.chunk_end) v.chunk_end(pos);
        break;
      }
      case Opcode::kMessageIndex:
        if (v.message_index) v.message_index(ParseMessageIndex(r.content.data(), r.content.size()));
        break;
      case Opcode::kMetadata:
        if (v.metadata) v.metadata(ParseMetadata(r.content.data(), r.content.size()), pos, r.length);
        break;
      case Opcode::kHeader:
      case Opcode::kFooter:
        throw McapError(name_ + ": unexpected Header/Footer in the data section" + At(pos));
      default:
        break;  // attachments and unknown records are skipped
    }
    Bytes prefix(kRecordPrefix);
    prefix[0] = static_cast<std::uint8_t>(r.op);
    for (int i = 0; i < 8; ++i) prefix[1 + i] = static_cast<std::uint8_t>((r.length - kRecordPrefix) >> (8 * i));
    crc = Crc32Update(crc, prefix.data(), prefix.size());
    crc = Crc32Update(crc, r.content.data(), r.content.size());
    pos += r.length;
    if (stop_offset != nullptr) *stop_offset = pos;
  }
}

Metadata McapReader::ReadMetadata(const MetadataIndex& index) {
  const RawRecord r = ReadRecord(index.offset, size_);
  if (r.op != Opcode::kMetadata || (index.length != 0 && r.length != index.length)) {
    throw McapError(name_ + ": metadata index does not point to a Metadata record" + At(index.offset));
  }
  return ParseMetadata(r.content.data(), r.content.size());
}

void McapReader::ReadMessages(const std::function<void(const Message&)>& callback,
                              const ReadOptions& options) {
  if (!have_summary_) throw McapError(name_ + ": indexed read needs a summary (ReadSummary)");
  std::vector<const ChunkIndex*> chunks;
  for (const auto& ci : summary_.chunk_indexes) {
    if (ci.message_end_time < options.start_time || ci.message_start_time > options.end_time) continue;
    chunks.push_back(&ci);
  }
  std::stable_sort(chunks.begin(), chunks.end(), [](const ChunkIndex* a, const ChunkIndex* b) {
    return a->message_start_time < b->message_start_time;
  });

  struct Pending {
    std::uint64_t log_time;
    std::uint64_t order;  // chunk ordinal and position: file order among equal times
    Message message;
  };
  auto later = [](const Pending& a, const Pending& b) {
    return a.log_time != b.log_time ? a.log_time > b.log_time : a.order > b.order;
  };
  std::priority_queue<Pending, std::vector<Pending>, decltype(later)> heap(later);

  auto load = [&](std::size_t k) {
    const ChunkIndex& ci = *chunks[k];
    const Bytes records = ReadChunkRecords(ci.chunk_start_offset, ci.chunk_length);
    const std::uint64_t index_end = ci.chunk_start_offset + ci.chunk_length + ci.message_index_length;
    std::uint64_t seq = 0;
    for (const auto& [channel_id, mi_offset] : ci.message_index_offsets) {
      if (options.channel_ids && options.channel_ids->count(channel_id) == 0) continue;
      if (mi_offset < ci.chunk_start_offset + ci.chunk_length || mi_offset >= index_end) {
        throw McapError(name_ + ": message index offset outside its chunk's index" + At(mi_offset));
      }
      const RawRecord r = ReadRecord(mi_offset, std::min(index_end, size_));
      if (r.op != Opcode::kMessageIndex) throw McapError(name_ + ": no Message Index" + At(mi_offset));
      const MessageIndex mi = ParseMessageIndex(r.content.data(), r.content.size());
      if (mi.channel_id != channel_id) {
        throw McapError(name_ + ": message index for the wrong channel" + At(mi_offset));
      }
      for (const auto& e : mi.records) {
        if (e.log_time < options.start_time || e.log_time > options.end_time) continue;
        if (e.offset > records.size() || records.size() - e.offset < kRecordPrefix) {
          throw McapError(name_ + ": message index entry outside the chunk" + At(ci.chunk_start_offset));
        }
        const std::uint64_t len = LoadU64(records.data() + e.offset + 1);
        if (records[e.offset] != static_cast<std::uint8_t>(Opcode::kMessage) ||
            len > records.size() - e.offset - kRecordPrefix) {
          throw McapError(name_ + ": message index entry does not point to a message" +
                          At(ci.chunk_start_offset));
        }
        Message m = ParseMessage(records.data() + e.offset + kRecordPrefix, len);
        if (m.channel_id != channel_id || m.log_time != e.log_time) {
          throw McapError(name_ + ": message index entry disagrees with its message" +
                          At(ci.chunk_start_offset));
        }
        heap.push(Pending{m.log_time, (static_cast<std::uint64_t>(k) << 32) | e.offset, std::move(m)});
        ++seq;
      }
    }
    (void)seq;
  };

  std::size_t next = 0;
  while (next < chunks.size() || !heap.empty()) {
    // Load every chunk that may hold a message earlier than the heap's earliest.
    while (next < chunks.size() &&
           (heap.empty() || chunks[next]->message_start_time <= heap.top().log_time)) {
      load(next++);
    }
    if (heap.empty()) continue;
    callback(heap.top().message);
    heap.pop();
  }
}

}  // namespace stork::bag
