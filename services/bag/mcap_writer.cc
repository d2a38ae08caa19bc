#include "mcap_writer.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>

#include "crc32.h"
#include "mcap_compression.h"

namespace stork::bag {

McapWriter::McapWriter(const std::string& path, McapWriterOptions options)
    : path_(path), options_(std::move(options)), data_crc_(kCrc32Init) {
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) throw McapError("cannot create " + path + ": " + std::strerror(errno));
  if (options_.chunk_size == 0) options_.chunk_size = 1;
  Bytes out(kMcapMagic, kMcapMagic + 8);
  AppendHeader(out, Header{options_.profile, options_.library});
  WriteOut(out, true);
}

McapWriter::~McapWriter() {
  if (fd_ < 0) return;
  try {
    Close();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: closing failed: %s\n", path_.c_str(), e.what());
    if (fd_ >= 0) ::close(fd_);
  }
}

void McapWriter::WriteOut(const Bytes& bytes, bool data_section) {
  if (fd_ < 0) throw McapError(path_ + ": writer is closed");
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd_, bytes.data() + done, bytes.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      failed_ = true;
      throw McapError("write to " + path_ + " failed at byte " + std::to_string(offset_ + done) +
                      ": " + std::strerror(errno));
    }
    done += static_cast<std::size_t>(n);
  }
  if (data_section) data_crc_ = Crc32Update(data_crc_, bytes.data(), bytes.size());
  offset_ += bytes.size();
}

std::uint16_t McapWriter::AddSchema(const std::string& name, const std::string& encoding,
                                    const Bytes& data) {
  for (const auto& s : schemas_) {
    if (s.name == name && s.encoding == encoding && s.data == data) return s.id;
  }
  if (schemas_.size() >= 0xFFFE) throw McapError(path_ + ": too many schemas");
  Schema s{static_cast<std::uint16_t>(schemas_.size() + 1), name, encoding, data};
  Bytes out;
  AppendSchema(out, s);
  WriteOut(out, true);
  schemas_.push_back(std::move(s));
  stats_.schema_count = static_cast<std::uint16_t>(schemas_.size());
  return schemas_.back().id;
}

std::uint16_t McapWriter::AddChannel(const std::string& topic, const std::string& message_encoding,
                                     std::uint16_t schema_id, const StringMap& metadata) {
  if (schema_id > schemas_.size()) {
    throw McapError(path_ + ": channel " + topic + " refers to unknown schema " +
                    std::to_string(schema_id));
  }
  if (channels_.size() >= 0xFFFF) throw McapError(path_ + ": too many channels");
  Channel c{static_cast<std::uint16_t>(channels_.size()), schema_id, topic, message_encoding,
            metadata};
  Bytes out;
  AppendChannel(out, c);
  WriteOut(out, true);
  channels_.push_back(std::move(c));
  stats_.channel_count = static_cast<std::uint32_t>(channels_.size());
  return channels_.back().id;
}

void McapWriter::Write(std::uint16_t channel_id, std::uint32_t sequence, std::uint64_t log_time,
                       std::uint64_t publish_time, const std::uint8_t* data, std::size_t size) {
  if (channel_id >= channels_.size()) {
    throw McapError(path_ + ": message on unknown channel " + std::to_string(channel_id));
  }
  MessageIndex& index = chunk_index_[channel_id];
  index.channel_id = channel_id;
  index.records.push_back({log_time, chunk_.size()});
  AppendMessage(chunk_, channel_id, sequence, log_time, publish_time, data, size);
  if (chunk_messages_ == 0) {
    chunk_start_ = chunk_end_ = log_time;
  } else {
    chunk_start_ = std::min(chunk_start_, log_time);
    chunk_end_ = std::max(chunk_end_, log_time);
  }
  ++chunk_messages_;
  if (stats_.message_count == 0) {
    stats_.message_start_time = stats_.message_end_time = log_time;
  } else {
    stats_.message_start_time = std::min(stats_.message_start_time, log_time);
    stats_.message_end_time = std::max(stats_.message_end_time, log_time);
  }
  ++stats_.message_count;
  ++stats_.channel_message_counts[channel_id];
  if (chunk_.size() >= options_.chunk_size) FlushChunk();
}

void McapWriter::FlushChunk() {
  if (chunk_messages_ == 0) return;
  ChunkHeader header;
  header.message_start_time = chunk_start_;
  header.message_end_time = chunk_end_;
  header.uncompressed_size = chunk_.size();
  header.uncompressed_crc = Crc32(chunk_.data(), chunk_.size());
  header.compression = CompressionName(options_.compression);
  const Bytes records = Compress(options_.compression, chunk_.data(), chunk_.size(), options_.zstd_level);
  header.compressed_size = records.size();

  ChunkIndex ci;
  ci.message_start_time = chunk_start_;
  ci.message_end_time = chunk_end_;
  ci.chunk_start_offset = offset_;
  ci.compression = header.compression;
  ci.compressed_size = records.size();
  ci.uncompressed_size = chunk_.size();

  Bytes out;
  AppendChunk(out, header, records);
  ci.chunk_length = out.size();
  for (auto& [channel_id, index] : chunk_index_) {
    std::stable_sort(index.records.begin(), index.records.end(),
                     [](const MessageIndexEntry& a, const MessageIndexEntry& b) {
                       return a.log_time < b.log_time;
                     });
    ci.message_index_offsets[channel_id] = offset_ + out.size();
    AppendMessageIndex(out, index);
  }
  ci.message_index_length = out.size() - ci.chunk_length;
  WriteOut(out, true);  // one write(2): the chunk and its indexes land together
  chunk_indexes_.push_back(std::move(ci));
  ++stats_.chunk_count;
  chunk_.clear();
  chunk_index_.clear();
  chunk_messages_ = 0;
}

void McapWriter::AddMetadata(const Metadata& metadata) {
  Bytes out;
  AppendMetadata(out, metadata);
  metadata_indexes_.push_back({offset_, out.size(), metadata.name});
  WriteOut(out, true);
  ++stats_.metadata_count;
}

void McapWriter::Close() {
  if (fd_ < 0) return;
  if (failed_) {
    ::close(fd_);
    fd_ = -1;
    throw McapError(path_ + ": not finalized after a failed write; complete chunks are readable"
                    " (stork-bag recover)");
  }
  FlushChunk();
  Bytes data_end;
  AppendDataEnd(data_end, Crc32Final(data_crc_));
  WriteOut(data_end, false);

  // Summary: records grouped by opcode, each group indexed by a Summary Offset record.
  const std::uint64_t summary_start = offset_;
  Bytes summary;
  std::vector<SummaryOffset> groups;
  auto group = [&](Opcode op, auto&& append_all) {
    const std::size_t begin = summary.size();
    append_all();
    if (summary.size() > begin) {
      groups.push_back({static_cast<std::uint8_t>(op), summary_start + begin, summary.size() - begin});
    }
  };
  group(Opcode::kSchema, [&] {
    for (const auto& s : schemas_) AppendSchema(summary, s);
  });
  group(Opcode::kChannel, [&] {
    for (const auto& c : channels_) AppendChannel(summary, c);
  });
  group(Opcode::kStatistics, [&] { AppendStatistics(summary, stats_); });
  group(Opcode::kChunkIndex, [&] {
    for (const auto& ci : chunk_indexes_) AppendChunkIndex(summary, ci);
  });
  group(Opcode::kMetadataIndex, [&] {
    for (const auto& mi : metadata_indexes_) AppendMetadataIndex(summary, mi);
  });
  const std::uint64_t summary_offset_start = summary_start + summary.size();
  for (const auto& g : groups) AppendSummaryOffset(summary, g);

  // Footer: the CRC covers the summary, the summary offsets and the footer up to summary_crc.
  Footer footer{summary_start, summary_offset_start, 0};
  Bytes tail;
  AppendFooter(tail, footer);
  std::uint32_t crc = Crc32Update(kCrc32Init, summary.data(), summary.size());
  crc = Crc32Update(crc, tail.data(), tail.size() - 4);
  footer.summary_crc = Crc32Final(crc);
  tail.clear();
  AppendFooter(tail, footer);
  tail.insert(tail.end(), kMcapMagic, kMcapMagic + 8);
  summary.insert(summary.end(), tail.begin(), tail.end());
  WriteOut(summary, false);
  const int fd = fd_;
  fd_ = -1;
  if (::fsync(fd) != 0 && errno != EINVAL) {
    const int err = errno;
    ::close(fd);
    throw McapError("fsync " + path_ + ": " + std::strerror(err));
  }
  if (::close(fd) != 0) throw McapError("close " + path_ + ": " + std::strerror(errno));
}

}  // namespace stork::bag
