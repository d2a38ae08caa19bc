#include "bag_tools.h"

#include <algorithm>
#include <cinttypes>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <memory>
#include <set>

#include "bag_metadata.h"
#include "idl.h"
#include "mcap_reader.h"

namespace stork::bag {
namespace {

std::string HumanBytes(double b) {
  const char* units[] = {"B", "KiB", "MiB", "GiB", "TiB"};
  int u = 0;
  while (b >= 1024 && u < 4) {
    b /= 1024;
    ++u;
  }
  char buf[32];
  std::snprintf(buf, sizeof buf, u == 0 ? "%.0f %s" : "%.1f %s", b, units[u]);
  return buf;
}

std::string Iso(std::uint64_t ns) {
  const std::time_t s = static_cast<std::time_t>(ns / 1000000000ull);
  std::tm tm{};
  gmtime_r(&s, &tm);
  char buf[64];
  std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M:%S", &tm);
  char out[96];
  std::snprintf(out, sizeof out, "%s.%03u UTC", buf,
                static_cast<unsigned>((ns / 1000000ull) % 1000ull));
  return out;
}

}  // namespace

BagInfo ReadBagInfo(const std::string& path) {
  McapReader reader(path);
  BagInfo info;
  info.file_bytes = reader.size();
  std::map<std::uint16_t, ChannelInfo> channels;
  std::map<std::uint16_t, Schema> schemas;
  std::vector<Metadata> metadata;
  auto on_message = [&](const Message& m) {
    ChannelInfo& c = channels[m.channel_id];
    ++c.count;
    c.bytes += m.data.size();
    if (info.messages == 0) {
      info.start_ns = info.end_ns = m.log_time;
    } else {
      info.start_ns = std::min(info.start_ns, m.log_time);
      info.end_ns = std::max(info.end_ns, m.log_time);
    }
    ++info.messages;
  };
  bool summary = false;
  try {
    summary = reader.ReadSummary();
  } catch (const McapError&) {
    summary = false;  // not closed: fall back to streaming (and say so)
  }
  info.has_summary = summary;
  if (summary) {
    const Summary& s = reader.summary();
    schemas = s.schemas;
    for (const auto& [id, c] : s.channels) {
      channels[id].id = id;
      channels[id].topic = c.topic;
      channels[id].type = schemas.count(c.schema_id) != 0 ? schemas[c.schema_id].name : "";
      channels[id].schema_encoding =
          schemas.count(c.schema_id) != 0 ? schemas[c.schema_id].encoding : "";
    }
    for (const auto& ci : s.chunk_indexes) {
      ++info.chunks;
      info.compressed_bytes += ci.compressed_size;
      info.uncompressed_bytes += ci.uncompressed_size;
      ++info.chunks_by_compression[ci.compression.empty() ? "none" : ci.compression];
    }
    for (const auto& mi : s.metadata_indexes) metadata.push_back(reader.ReadMetadata(mi));
    reader.ReadMessages(on_message);
  } else {
    ScanVisitor v;
    v.schema = [&](const Schema& sc) { schemas[sc.id] = sc; };
    v.channel = [&](const Channel& c) {
      channels[c.id].id = c.id;
      channels[c.id].topic = c.topic;
      channels[c.id].type = schemas.count(c.schema_id) != 0 ? schemas[c.schema_id].name : "";
      channels[c.id].schema_encoding =
          schemas.count(c.schema_id) != 0 ? schemas[c.schema_id].encoding : "";
    };
    v.chunk = [&](std::uint64_t, std::uint64_t, const ChunkHeader& h) {
      ++info.chunks;
      info.compressed_bytes += h.compressed_size;
      info.uncompressed_bytes += h.uncompressed_size;
      ++info.chunks_by_compression[h.compression.empty() ? "none" : h.compression];
    };
    v.message = on_message;
    v.metadata = [&](const Metadata& m, std::uint64_t, std::uint64_t) { metadata.push_back(m); };
    try {
      reader.Scan(v);
    } catch (const McapError&) {
      // A killed recording: report what is readable.
    }
  }
  for (auto& [id, c] : channels) {
    c.id = id;
    info.channels.push_back(c);
  }
  for (const auto& m : metadata) {
    info.metadata_names.push_back(m.name);
    if (m.name != kRecordingMetadataName) continue;
    for (const auto& [topic, c] : ParseRecordingMetadata(m)) {
      char buf[160];
      std::snprintf(buf, sizeof buf, "%llu of %llu received, %llu lost%s",
                    static_cast<unsigned long long>(c.received),
                    static_cast<unsigned long long>(c.sent),
                    static_cast<unsigned long long>(c.lost),
                    c.before_start > 0
                        ? (", " + std::to_string(c.before_start) + " sent before recording").c_str()
                        : "");
      info.drops[topic] = buf;
    }
  }
  return info;
}

void PrintBagInfo(const BagInfo& info, const std::string& path, std::ostream& out) {
  const double duration = info.messages > 1 ? static_cast<double>(info.end_ns - info.start_ns) * 1e-9 : 0.0;
  char buf[512];
  out << "path:         " << path << "\n";
  out << "size:         " << HumanBytes(static_cast<double>(info.file_bytes)) << "\n";
  if (!info.has_summary) {
    out << "summary:      MISSING (recording not closed; `stork-bag recover` rewrites it)\n";
  }
  std::snprintf(buf, sizeof buf, "%.3f s", duration);
  out << "duration:     " << buf << "\n";
  if (info.messages > 0) {
    out << "start:        " << Iso(info.start_ns) << "\n";
    out << "end:          " << Iso(info.end_ns) << "\n";
  }
  out << "messages:     " << info.messages << "\n";
  std::string comp;
  for (const auto& [name, n] : info.chunks_by_compression) {
    comp += (comp.empty() ? "" : ", ") + name + " (" + std::to_string(n) + " chunks)";
  }
  std::snprintf(buf, sizeof buf, "%s; %s -> %s (%.1f%%)", comp.empty() ? "no chunks" : comp.c_str(),
                HumanBytes(static_cast<double>(info.uncompressed_bytes)).c_str(),
                HumanBytes(static_cast<double>(info.compressed_bytes)).c_str(),
                info.uncompressed_bytes > 0
                    ? 100.0 * static_cast<double>(info.compressed_bytes) /
                          static_cast<double>(info.uncompressed_bytes)
                    : 0.0);
  out << "compression:  " << buf << "\n";
  out << "topics:\n";
  for (const auto& c : info.channels) {
    const double rate = duration > 0 ? static_cast<double>(c.count) / duration : 0.0;
    std::snprintf(buf, sizeof buf, "  %-28s %-34s %8llu msgs %9.1f Hz %10s", c.topic.c_str(),
                  (c.type.empty() ? "(no schema)" : c.type).c_str(),
                  static_cast<unsigned long long>(c.count), rate,
                  HumanBytes(static_cast<double>(c.bytes)).c_str());
    out << buf;
    auto d = info.drops.find(c.topic);
    out << "  drops: " << (d == info.drops.end() ? "not recorded" : d->second) << "\n";
  }
  if (info.drops.empty()) out << "drops:        no stork.recording metadata in this file\n";
}

std::vector<std::string> ExportCsv(const std::string& path, const std::string& dir,
                                   const std::vector<std::string>& topics, std::ostream& log) {
  McapReader reader(path);
  if (!reader.ReadSummary()) {
    throw McapError(path + " has no summary; run `stork-bag recover` first");
  }
  std::filesystem::create_directories(dir);
  const Summary& summary = reader.summary();
  const std::set<std::string> wanted(topics.begin(), topics.end());

  struct Out {
    std::unique_ptr<std::ofstream> file;
    std::unique_ptr<IdlRegistry> idl;  // null: no decodable schema
    std::string type;
    std::string path;
    std::uint64_t errors = 0;
  };
  std::map<std::uint16_t, Out> outs;
  ReadOptions ro;
  ro.channel_ids.emplace();
  for (const auto& [id, c] : summary.channels) {
    if (!wanted.empty() && wanted.count(c.topic) == 0) continue;
    Out o;
    std::string name = c.topic;
    std::replace(name.begin(), name.end(), '/', '_');
    o.path = (std::filesystem::path(dir) / (name + ".csv")).string();
    o.file = std::make_unique<std::ofstream>(o.path);
    if (!*o.file) throw std::runtime_error("cannot write " + o.path);
    std::vector<std::string> columns;
    auto s = summary.schemas.find(c.schema_id);
    if (c.message_encoding == "cdr" && s != summary.schemas.end() && s->second.encoding == "omgidl") {
      try {
        auto reg = std::make_unique<IdlRegistry>();
        reg->Parse(std::string(s->second.data.begin(), s->second.data.end()));
        columns = reg->Columns(s->second.name);
        o.idl = std::move(reg);
        o.type = s->second.name;
      } catch (const IdlError& e) {
        log << c.topic << ": schema not decodable (" << e.what() << "): sizes only\n";
        columns.clear();
      }
    } else {
      log << c.topic << ": no omgidl schema: sizes only\n";
    }
    *o.file << "log_time_ns,publish_time_ns,sequence";
    if (o.idl) {
      for (const auto& col : columns) *o.file << ',' << col;
    } else {
      *o.file << ",size_bytes";
    }
    *o.file << '\n';
    ro.channel_ids->insert(id);
    outs.emplace(id, std::move(o));
  }
  reader.ReadMessages(
      [&](const Message& m) {
        Out& o = outs.at(m.channel_id);
        std::ofstream& f = *o.file;
        f << m.log_time << ',' << m.publish_time << ',' << m.sequence;
        if (o.idl) {
          try {
            for (const auto& v : o.idl->Decode(o.type, m.data.data(), m.data.size())) f << ',' << v;
          } catch (const IdlError& e) {
            if (o.errors++ == 0) log << o.path << ": " << e.what() << " (row left short)\n";
          }
        } else {
          f << ',' << m.data.size();
        }
        f << '\n';
      },
      ro);
  std::vector<std::string> written;
  for (auto& [id, o] : outs) {
    o.file->close();
    if (!*o.file) throw std::runtime_error("writing " + o.path + " failed");
    written.push_back(o.path);
  }
  return written;
}

}  // namespace stork::bag
