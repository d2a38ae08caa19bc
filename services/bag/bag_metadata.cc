#include "bag_metadata.h"

#include <cstdlib>
#include <sstream>

namespace stork::bag {

Metadata MakeRecordingMetadata(const std::map<std::string, TopicCounts>& counts,
                               std::uint64_t start_ns, std::uint64_t end_ns) {
  Metadata m;
  m.name = kRecordingMetadataName;
  std::string topics;
  for (const auto& [topic, c] : counts) {
    if (!topics.empty()) topics += ',';
    topics += topic;
    m.metadata[topic + ".received"] = std::to_string(c.received);
    m.metadata[topic + ".sent"] = std::to_string(c.sent);
    m.metadata[topic + ".lost"] = std::to_string(c.lost);
    m.metadata[topic + ".before_start"] = std::to_string(c.before_start);
    m.metadata[topic + ".writers"] = std::to_string(c.writers);
    m.metadata[topic + ".sample_lost_status"] = std::to_string(c.sample_lost_status);
  }
  m.metadata["topics"] = topics;
  m.metadata["start_ns"] = std::to_string(start_ns);
  m.metadata["end_ns"] = std::to_string(end_ns);
  return m;
}

std::map<std::string, TopicCounts> ParseRecordingMetadata(const Metadata& m) {
  auto num = [&](const std::string& key) -> std::uint64_t {
    auto it = m.metadata.find(key);
    return it == m.metadata.end() ? 0 : std::strtoull(it->second.c_str(), nullptr, 10);
  };
  std::map<std::string, TopicCounts> out;
  auto it = m.metadata.find("topics");
  if (it == m.metadata.end()) return out;
  std::istringstream in(it->second);
  std::string topic;
  while (std::getline(in, topic, ',')) {
    if (topic.empty()) continue;
    TopicCounts c;
    c.received = num(topic + ".received");
    c.sent = num(topic + ".sent");
    c.lost = num(topic + ".lost");
    c.before_start = num(topic + ".before_start");
    c.writers = num(topic + ".writers");
    c.sample_lost_status = num(topic + ".sample_lost_status");
    out[topic] = c;
  }
  return out;
}

}  // namespace stork::bag
