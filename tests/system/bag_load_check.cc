#include "bag_load_check.h"

#include <algorithm>
#include <filesystem>
#include <iomanip>
#include <map>
#include <ostream>
#include <sstream>
#include <stdexcept>

#include "bag_load_content.h"
#include "bag_metadata.h"
#include "mcap_reader.h"

namespace stork::bagload {
namespace {

/// Values after their keys in a "key value key value ..." line.
std::map<std::string, std::string> KeyValues(std::istringstream& in) {
  std::map<std::string, std::string> kv;
  std::string k, v;
  while (in >> k >> v) kv[k] = v;
  return kv;
}

std::uint64_t U64(const std::map<std::string, std::string>& kv, const std::string& key,
                  const std::string& line) {
  auto it = kv.find(key);
  if (it == kv.end()) throw std::runtime_error("publisher report: no '" + key + "' in: " + line);
  std::size_t used = 0;
  const unsigned long long v = std::stoull(it->second, &used);
  if (used != it->second.size()) {
    throw std::runtime_error("publisher report: '" + key + "' is not a count in: " + line);
  }
  return v;
}

std::string Str(const std::map<std::string, std::string>& kv, const std::string& key) {
  auto it = kv.find(key);
  return it == kv.end() ? std::string() : it->second;
}

int TopicIndex(const std::string& topic) {
  for (std::size_t i = 0; i < kLoadTopics.size(); ++i) {
    if (topic == kLoadTopics[i]) return static_cast<int>(i);
  }
  return -1;
}

}  // namespace

PublisherReport ParsePublisherReport(const std::string& text) {
  PublisherReport r;
  std::istringstream lines(text);
  std::string line;
  bool have_ticks = false;
  while (std::getline(lines, line)) {
    std::istringstream in(line);
    std::string first;
    if (!(in >> first)) continue;
    if (first == "topic") {
      WrittenTopic t;
      if (!(in >> t.topic)) throw std::runtime_error("publisher report: topic line without a name");
      const auto kv = KeyValues(in);
      t.written = U64(kv, "written", line);
      t.first_seq = U64(kv, "first_seq", line);
      t.last_seq = U64(kv, "last_seq", line);
      t.seq_jumps = U64(kv, "seq_jumps", line);
      t.failures = U64(kv, "failures", line);
      t.reliability = Str(kv, "reliability");
      t.guid = Str(kv, "guid");
      t.acked = Str(kv, "acked") != "0";
      if (TopicIndex(t.topic) < 0) throw std::runtime_error("publisher report: unknown topic " + t.topic);
      r.topics.push_back(t);
    } else if (first == "ticks") {
      std::istringstream rest(line);
      const auto kv = KeyValues(rest);
      r.ticks = U64(kv, "ticks", line);
      r.late_ticks = U64(kv, "late_ticks", line);
      r.seed = U64(kv, "seed", line);
      r.elapsed_s = std::stod(Str(kv, "elapsed_s"));
      r.max_late_ms = std::stod(Str(kv, "max_late_ms"));
      r.mode = Str(kv, "mode");
      have_ticks = true;
    }
  }
  if (r.topics.empty() || !have_ticks) {
    throw std::runtime_error("publisher report: no 'topic' or 'ticks' lines (did the publisher finish?)");
  }
  return r;
}

LoadCheck CheckLoadRecording(const std::string& mcap_path, const PublisherReport& report) {
  LoadCheck out;
  out.file_bytes = std::filesystem::file_size(mcap_path);
  bag::McapReader reader(mcap_path);
  if (!reader.ReadSummary()) throw bag::McapError(mcap_path + ": no summary section");
  reader.Scan({});  // every chunk CRC and the data-section CRC

  std::map<std::string, bag::TopicCounts> recording;
  bool have_recording = false;
  for (const auto& mi : reader.summary().metadata_indexes) {
    if (mi.name == bag::kRecordingMetadataName) {
      recording = bag::ParseRecordingMetadata(reader.ReadMetadata(mi));
      have_recording = true;
    }
  }

  // Per written topic: which of the writer's sequence numbers the file holds, how often.
  struct State {
    TopicCheck check;
    const WrittenTopic* written = nullptr;
    std::vector<std::uint8_t> seen;  // index = seq - first_seq
    std::uint32_t last_seq32 = 0;
    bool any = false;
    int topic_index = -1;
  };
  std::map<std::uint16_t, State*> by_channel;
  std::vector<State> states(report.topics.size());
  for (std::size_t i = 0; i < report.topics.size(); ++i) {
    const WrittenTopic& w = report.topics[i];
    State& s = states[i];
    s.written = &w;
    s.topic_index = TopicIndex(w.topic);
    s.check.topic = w.topic;
    s.check.reliability = w.reliability;
    s.check.written = w.written;
    s.seen.assign(w.written, 0);
    for (const auto& [id, c] : reader.summary().channels) {
      if (c.topic != w.topic) continue;
      by_channel[id] = &s;
      auto rel = c.metadata.find("reliability");
      if (rel != c.metadata.end()) s.check.channel_reliability = rel->second;
    }
    if (auto it = recording.find(w.topic); it != recording.end()) {
      s.check.have_recording_metadata = true;
      s.check.rec_received = it->second.received;
      s.check.rec_lost = it->second.lost;
      s.check.rec_sample_lost_status = it->second.sample_lost_status;
      s.check.rec_before_start = it->second.before_start;
      s.check.rec_writers = it->second.writers;
    }
  }

  reader.ReadMessages([&](const bag::Message& m) {
    ++out.messages;
    auto it = by_channel.find(m.channel_id);
    if (it == by_channel.end()) return;
    State& s = *it->second;
    TopicCheck& c = s.check;
    ++c.recorded;
    c.payload_bytes += m.data.size();
    // The file keeps the low 32 bits of the writer's 64-bit sequence number; the index relative
    // to the writer's first number is exact while a writer writes fewer than 2^32 samples.
    const std::uint32_t idx = m.sequence - static_cast<std::uint32_t>(s.written->first_seq);
    if (s.any && static_cast<std::int32_t>(m.sequence - s.last_seq32) < 0) ++c.out_of_order;
    s.any = true;
    s.last_seq32 = m.sequence;
    if (idx >= s.seen.size()) {
      ++c.out_of_range;
      return;
    }
    if (s.seen[idx]++ != 0) {
      ++c.duplicates;
      return;
    }
    std::uint64_t tick = 0;
    std::int64_t stamp = 0;
    if (!PayloadHeader(m.data.data(), m.data.size(), &tick, &stamp) || m.data[1] != 1 ||
        tick != idx || stamp != Stamp(report.seed, static_cast<std::uint32_t>(s.topic_index), idx)) {
      ++c.bad_payload;
    }
  });

  out.ok = true;
  auto fail = [&](const std::string& why) {
    out.ok = false;
    out.problems.push_back(why);
  };
  for (State& s : states) {
    TopicCheck& c = s.check;
    const WrittenTopic& w = *s.written;
    out.written += w.written;
    c.missing = static_cast<std::uint64_t>(std::count(s.seen.begin(), s.seen.end(), 0));
    for (std::uint64_t k = 0; k < s.seen.size() && c.gaps.size() < 10; ++k) {
      if (s.seen[k] != 0) continue;
      std::uint64_t end = k;
      while (end + 1 < s.seen.size() && s.seen[end + 1] == 0) ++end;
      c.gaps.emplace_back(k, end);
      k = end;
    }
    const std::string t = c.topic + ": ";
    std::vector<std::string> mine;
    if (w.failures != 0 || w.seq_jumps != 0) {
      mine.push_back(t + std::to_string(w.failures) + " write failures and " +
                     std::to_string(w.seq_jumps) + " sequence jumps at the writer");
    }
    if (!w.acked) {
      mine.push_back(t + "the reliable writer's samples were not all acknowledged within 10 s");
    }
    if (w.last_seq - w.first_seq + 1 != w.written && w.written != 0) {
      mine.push_back(t + "the writer's sequence numbers do not span its writes");
    }
    if (c.recorded != c.written) {
      mine.push_back(t + std::to_string(c.recorded) + " messages in the file, " +
                     std::to_string(c.written) + " written");
    }
    if (c.missing != 0) mine.push_back(t + std::to_string(c.missing) + " writer sequence numbers missing");
    if (c.duplicates != 0) mine.push_back(t + std::to_string(c.duplicates) + " duplicates");
    if (c.out_of_range != 0) {
      mine.push_back(t + std::to_string(c.out_of_range) + " sequence numbers the writer did not write");
    }
    if (c.bad_payload != 0) {
      mine.push_back(t + std::to_string(c.bad_payload) + " payloads not the ones written under their number");
    }
    if (c.channel_reliability != c.reliability) {
      mine.push_back(t + "channel reliability '" + c.channel_reliability + "', writer '" +
                     c.reliability + "'");
    }
    if (!have_recording || !c.have_recording_metadata) {
      mine.push_back(t + "no stork.recording accounting in the file");
    } else if (c.rec_received != c.written || c.rec_lost != 0 || c.rec_sample_lost_status != 0 ||
               c.rec_before_start != 0 || c.rec_writers != 1) {
      std::ostringstream s2;
      s2 << t << "the recorder's accounting: received " << c.rec_received << ", lost " << c.rec_lost
         << ", SampleLostStatus " << c.rec_sample_lost_status << ", before start "
         << c.rec_before_start << ", writers " << c.rec_writers;
      mine.push_back(s2.str());
    }
    c.ok = mine.empty();
    for (auto& p : mine) fail(p);
  }
  if (report.topics.size() != kLoadTopics.size()) {
    fail("the publisher reported " + std::to_string(report.topics.size()) + " topics, not " +
         std::to_string(kLoadTopics.size()));
  }
  for (State& s : states) out.topics.push_back(std::move(s.check));
  return out;
}

void PrintLoadCheck(const LoadCheck& check, std::ostream& out) {
  out << std::left << std::setw(26) << "topic" << std::right << std::setw(12) << "reliability"
      << std::setw(10) << "written" << std::setw(10) << "recorded" << std::setw(8) << "missing"
      << std::setw(6) << "dups" << std::setw(6) << "bad" << std::setw(13) << "bytes" << "  ok\n";
  for (const auto& c : check.topics) {
    out << std::left << std::setw(26) << c.topic << std::right << std::setw(12) << c.reliability
        << std::setw(10) << c.written << std::setw(10) << c.recorded << std::setw(8) << c.missing
        << std::setw(6) << c.duplicates << std::setw(6) << (c.bad_payload + c.out_of_range)
        << std::setw(13) << c.payload_bytes << "  " << (c.ok ? "yes" : "NO") << "\n";
  }
  out << "file " << check.file_bytes << " bytes, " << check.messages << " messages, "
      << check.written << " written: " << (check.ok ? "nothing lost" : "FAILED") << "\n";
  for (const auto& p : check.problems) out << "  problem: " << p << "\n";
  for (const auto& c : check.topics) {
    if (c.gaps.empty()) continue;
    out << "  gaps in " << c.topic << " (write index from-to):";
    for (const auto& [from, to] : c.gaps) out << " " << from << "-" << to;
    out << (c.gaps.size() == 10 ? " ...\n" : "\n");
  }
}

std::string LoadCheckJson(const LoadCheck& check) {
  std::ostringstream j;
  auto quote = [](const std::string& s) {
    std::string q = "\"";
    for (char ch : s) {
      if (ch == '"' || ch == '\\') q += '\\';
      q += ch;
    }
    return q + "\"";
  };
  j << "{\"ok\": " << (check.ok ? "true" : "false") << ", \"file_bytes\": " << check.file_bytes
    << ", \"messages\": " << check.messages << ", \"written\": " << check.written << ", \"topics\": {";
  for (std::size_t i = 0; i < check.topics.size(); ++i) {
    const auto& c = check.topics[i];
    j << (i ? ", " : "") << quote(c.topic) << ": {\"reliability\": " << quote(c.reliability)
      << ", \"written\": " << c.written << ", \"recorded\": " << c.recorded
      << ", \"missing\": " << c.missing << ", \"duplicates\": " << c.duplicates
      << ", \"out_of_range\": " << c.out_of_range << ", \"bad_payload\": " << c.bad_payload
      << ", \"out_of_order\": " << c.out_of_order << ", \"payload_bytes\": " << c.payload_bytes
      << ", \"recorder_received\": " << c.rec_received << ", \"recorder_lost\": " << c.rec_lost
      << ", \"sample_lost_status\": " << c.rec_sample_lost_status
      << ", \"ok\": " << (c.ok ? "true" : "false") << "}";
  }
  j << "}, \"problems\": [";
  for (std::size_t i = 0; i < check.problems.size(); ++i) {
    j << (i ? ", " : "") << quote(check.problems[i]);
  }
  j << "]}";
  return j.str();
}

}  // namespace stork::bagload
