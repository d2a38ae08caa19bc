#include "mcap_recover.h"

#include <filesystem>
#include <map>
#include <memory>

#include "mcap_reader.h"
#include "mcap_writer.h"

namespace stork::bag {

RecoverResult RecoverMcap(const std::string& input, const std::string& output,
                          std::optional<Compression> compression) {
  std::error_code ec;
  if (std::filesystem::exists(output, ec) && std::filesystem::equivalent(input, output, ec)) {
    throw McapError("recover: output must not be the input file");
  }
  McapReader reader(input);
  RecoverResult result;
  result.input_bytes = reader.size();

  std::unique_ptr<McapWriter> writer;
  std::map<std::uint16_t, std::uint16_t> schema_ids;   // input id -> output id
  std::map<std::uint16_t, std::uint16_t> channel_ids;  // input id -> output id
  std::map<std::uint16_t, Schema> pending_schemas;     // seen, written on first use
  std::map<std::uint16_t, Channel> pending_channels;
  McapWriterOptions options;
  options.library = "stork-bag recover";
  if (compression) options.compression = *compression;
  bool compression_known = compression.has_value();

  auto ensure_writer = [&] {
    if (!writer) writer = std::make_unique<McapWriter>(output, options);
  };
  auto channel_for = [&](std::uint16_t in_id) -> std::optional<std::uint16_t> {
    if (auto it = channel_ids.find(in_id); it != channel_ids.end()) return it->second;
    auto c = pending_channels.find(in_id);
    if (c == pending_channels.end()) return std::nullopt;  // message before its channel: dropped
    ensure_writer();
    std::uint16_t out_schema = 0;
    if (c->second.schema_id != 0) {
      if (auto s = schema_ids.find(c->second.schema_id); s != schema_ids.end()) {
        out_schema = s->second;
      } else if (auto p = pending_schemas.find(c->second.schema_id); p != pending_schemas.end()) {
        out_schema = writer->AddSchema(p->second.name, p->second.encoding, p->second.data);
        schema_ids[c->second.schema_id] = out_schema;
        ++result.schemas;
      }
    }
    const std::uint16_t id =
        writer->AddChannel(c->second.topic, c->second.message_encoding, out_schema, c->second.metadata);
    channel_ids[in_id] = id;
    ++result.channels;
    return id;
  };

  ScanVisitor v;
  v.schema = [&](const Schema& s) { pending_schemas.emplace(s.id, s); };
  v.channel = [&](const Channel& c) { pending_channels.emplace(c.id, c); };
  v.chunk = [&](std::uint64_t, std::uint64_t, const ChunkHeader& h) {
    if (!compression_known) {
      options.compression = ParseCompression(h.compression);
      compression_known = true;
    }
    ++result.chunks;
  };
  v.message = [&](const Message& m) {
    if (auto id = channel_for(m.channel_id)) {
      writer->Write(*id, m.sequence, m.log_time, m.publish_time, m.data.data(), m.data.size());
      ++result.messages;
    }
  };
  v.metadata = [&](const Metadata& m, std::uint64_t, std::uint64_t) {
    ensure_writer();
    writer->AddMetadata(m);
    ++result.metadata;
  };

  std::uint64_t stop = 0;
  try {
    reader.Scan(v, &stop);
    result.complete = true;
  } catch (const McapError& e) {
    result.stop_reason = e.what();
  } catch (const std::invalid_argument& e) {  // unknown chunk compression name
    result.stop_reason = e.what();
  }
  result.good_bytes = stop;
  // Channels that never carried a message are kept too.
  for (const auto& [id, c] : pending_channels) channel_for(id);
  ensure_writer();
  Metadata note;
  note.name = "stork.recover";
  note.metadata = {{"source", input},
                   {"source_bytes", std::to_string(result.input_bytes)},
                   {"salvaged_bytes", std::to_string(result.good_bytes)},
                   {"salvaged_chunks", std::to_string(result.chunks)},
                   {"salvaged_messages", std::to_string(result.messages)},
                   {"source_complete", result.complete ? "true" : "false"},
                   {"stop_reason", result.stop_reason}};
  writer->AddMetadata(note);
  writer->Close();
  return result;
}

}  // namespace stork::bag
