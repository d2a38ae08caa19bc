#include "player.h"

#include <chrono>
#include <map>
#include <memory>
#include <set>
#include <thread>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <spdlog/spdlog.h>

#include "dds/qos.h"
#include "dds/security.h"
#include "mcap_reader.h"
#include "raw_type.h"

namespace fdds = eprosima::fastdds::dds;
using eprosima::fastrtps::types::ReturnCode_t;

namespace stork::bag {
namespace {

std::string Meta(const Channel& c, const std::string& key, const std::string& fallback) {
  auto it = c.metadata.find(key);
  return it == c.metadata.end() ? fallback : it->second;
}

/// Writer QoS mirrors the recorded writer's (channel metadata), so it is set here, not in XML.
fdds::DataWriterQos WriterQosFor(const Channel& c) {
  fdds::DataWriterQos qos = fdds::DATAWRITER_QOS_DEFAULT;
  const bool reliable = Meta(c, "reliability", "reliable") == "reliable";
  qos.reliability().kind = reliable ? fdds::RELIABLE_RELIABILITY_QOS : fdds::BEST_EFFORT_RELIABILITY_QOS;
  qos.reliability().max_blocking_time = eprosima::fastrtps::Duration_t(1, 0);
  const std::string durability = Meta(c, "durability", "volatile");
  qos.durability().kind = durability == "volatile" ? fdds::VOLATILE_DURABILITY_QOS
                                                   : fdds::TRANSIENT_LOCAL_DURABILITY_QOS;
  if (reliable) {
    qos.history().kind = fdds::KEEP_ALL_HISTORY_QOS;
    qos.resource_limits().max_samples = 5000;
    qos.resource_limits().max_samples_per_instance = 5000;
  } else {
    qos.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
    qos.history().depth = 1;
  }
  qos.resource_limits().allocated_samples = 64;
  qos.publish_mode().kind = fdds::SYNCHRONOUS_PUBLISH_MODE;
  // Deadline and liveliness as offered by the recorded writer: readers that request them match.
  auto ns_to_duration = [](const std::string& text) {
    const long long ns = std::stoll(text);
    return eprosima::fastrtps::Duration_t(static_cast<std::int32_t>(ns / 1000000000),
                                          static_cast<std::uint32_t>(ns % 1000000000));
  };
  if (const std::string d = Meta(c, "deadline_ns", ""); !d.empty()) {
    qos.deadline().period = ns_to_duration(d);
  }
  const std::string liveliness = Meta(c, "liveliness", "automatic");
  qos.liveliness().kind = liveliness == "manual_by_topic" ? fdds::MANUAL_BY_TOPIC_LIVELINESS_QOS
                          : liveliness == "manual_by_participant"
                              ? fdds::MANUAL_BY_PARTICIPANT_LIVELINESS_QOS
                              : fdds::AUTOMATIC_LIVELINESS_QOS;
  if (const std::string l = Meta(c, "liveliness_lease_ns", ""); !l.empty()) {
    const long long ns = std::stoll(l);
    qos.liveliness().lease_duration = ns_to_duration(l);
    qos.liveliness().announcement_period = ns_to_duration(std::to_string(ns / 4));
  }
  qos.endpoint().history_memory_policy = eprosima::fastrtps::rtps::DYNAMIC_REUSABLE_MEMORY_MODE;
  return qos;
}

}  // namespace

int RunPlay(const PlayOptions& options, const std::atomic<bool>& stop) {
  try {
    McapReader reader(options.input);
    if (!reader.ReadSummary()) {
      throw McapError(options.input + " has no summary; run `stork-bag recover` first");
    }
    const Summary& summary = reader.summary();
    const std::set<std::string> wanted(options.topics.begin(), options.topics.end());
    std::uint64_t t_first = UINT64_MAX;
    for (const auto& ci : summary.chunk_indexes) t_first = std::min(t_first, ci.message_start_time);
    if (summary.statistics && summary.statistics->message_count > 0) {
      t_first = summary.statistics->message_start_time;
    }
    if (t_first == UINT64_MAX) {
      spdlog::warn("{}: no messages", options.input);
      return 0;
    }

    stork::dds::LoadQosProfiles(stork::dds::ResolveQosFile(options.qos_file));
    auto* factory = fdds::DomainParticipantFactory::get_instance();
    // The common participant QoS (dds/security.h), as the recorder's. Under DDS-Security the
    // stork-bag identity may publish nothing (docs/security.md), so writers are refused below.
    const stork::dds::SecurityConfig security = stork::dds::ResolveSecurity("stork-bag");
    fdds::DomainParticipant* participant = factory->create_participant(
        static_cast<fdds::DomainId_t>(stork::dds::ResolveDomainId()),
        stork::dds::ParticipantQos(stork::dds::Mode::kLockstep, "stork-bag"));
    if (participant == nullptr) {
      throw std::runtime_error(
          security.enabled ? "cannot create the DDS participant with DDS-Security identity " +
                                 security.identity + " from " + security.dir
                           : std::string("cannot create the DDS participant"));
    }
    struct Cleanup {
      fdds::DomainParticipant* p;
      ~Cleanup() {
        p->delete_contained_entities();
        fdds::DomainParticipantFactory::get_instance()->delete_participant(p);
      }
    } cleanup{participant};
    fdds::Publisher* publisher = participant->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
    if (publisher == nullptr) throw std::runtime_error("cannot create a DDS publisher");

    std::map<std::uint16_t, fdds::DataWriter*> writers;
    ReadOptions ro;
    ro.channel_ids.emplace();
    for (const auto& [id, c] : summary.channels) {
      if (!wanted.empty() && wanted.count(c.topic) == 0) continue;
      std::string type = Meta(c, "dds_type", "");
      if (type.empty()) {
        auto s = summary.schemas.find(c.schema_id);
        if (s == summary.schemas.end()) {
          spdlog::warn("{}: no type name recorded, skipped", c.topic);
          continue;
        }
        type = s->second.name;
      }
      if (participant->find_type(type).empty()) {
        fdds::TypeSupport ts(new RawPubSubType(type, Meta(c, "topic_kind", "no_key") == "with_key"));
        if (ts.register_type(participant) != ReturnCode_t::RETCODE_OK) {
          throw std::runtime_error("cannot register type " + type);
        }
      }
      fdds::Topic* topic = participant->create_topic(c.topic, type, fdds::TOPIC_QOS_DEFAULT);
      if (topic == nullptr) throw std::runtime_error("cannot create topic " + c.topic);
      fdds::DataWriter* w = publisher->create_datawriter(topic, WriterQosFor(c));
      if (w == nullptr) {
        throw std::runtime_error(
            "cannot create a writer on " + c.topic +
            (security.enabled ? " (DDS-Security: identity " + security.identity +
                                    " may not publish it; replay on an insecure domain, "
                                    "docs/security.md)"
                              : std::string()));
      }
      writers[id] = w;
      ro.channel_ids->insert(id);
    }
    for (const auto& t : wanted) {
      bool found = false;
      for (const auto& [id, c] : summary.channels) found = found || c.topic == t;
      if (!found) spdlog::warn("topic {} is not in {}", t, options.input);
    }
    if (writers.empty()) {
      spdlog::error("nothing to play");
      return 1;
    }

    using Clock = std::chrono::steady_clock;
    if (options.wait_readers > 0) {
      const auto deadline = Clock::now() + std::chrono::duration<double>(options.wait_timeout_s);
      for (const auto& [id, w] : writers) {
        fdds::PublicationMatchedStatus st;
        while (!stop.load() && w->get_publication_matched_status(st) == ReturnCode_t::RETCODE_OK &&
               st.current_count < options.wait_readers && Clock::now() < deadline) {
          std::this_thread::sleep_for(std::chrono::milliseconds(10));
        }
        if (st.current_count < options.wait_readers) {
          spdlog::warn("{}: {} of {} readers matched after {} s", w->get_topic()->get_name(),
                       st.current_count, options.wait_readers, options.wait_timeout_s);
        }
      }
    }
    std::this_thread::sleep_for(std::chrono::duration<double>(options.delay_s));

    ro.start_time = t_first + static_cast<std::uint64_t>(options.start_s * 1e9);
    if (options.end_s) ro.end_time = t_first + static_cast<std::uint64_t>(*options.end_s * 1e9);
    std::uint64_t played = 0;
    std::uint64_t failed = 0;
    RawSample sample;
    do {
      const auto wall0 = Clock::now();
      std::uint64_t log0 = 0;
      bool first = true;
      reader.ReadMessages(
          [&](const Message& m) {
            if (stop.load()) throw std::runtime_error("stopped");
            if (first) {
              log0 = m.log_time;
              first = false;
            }
            const double dt = static_cast<double>(m.log_time - log0) * 1e-9 / options.rate;
            std::this_thread::sleep_until(wall0 + std::chrono::duration_cast<Clock::duration>(
                                                      std::chrono::duration<double>(dt)));
            sample.bytes = m.data;
            if (writers.at(m.channel_id)->write(&sample)) {
              ++played;
            } else {
              ++failed;
            }
          },
          ro);
    } while (options.loop && !stop.load());
    for (const auto& [id, w] : writers) {
      w->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(5, 0));
    }
    std::printf("played %llu messages%s\n", static_cast<unsigned long long>(played),
                failed > 0 ? (" (" + std::to_string(failed) + " writes failed)").c_str() : "");
    std::fflush(stdout);
    return failed > 0 ? 1 : 0;
  } catch (const std::runtime_error& e) {
    if (std::string(e.what()) == "stopped") {
      std::printf("play stopped\n");
      return 0;
    }
    spdlog::error("play: {}", e.what());
    return 1;
  } catch (const std::exception& e) {  // e.g. a malformed number in the channel metadata
    spdlog::error("play: {}", e.what());
    return 1;
  }
}

}  // namespace stork::bag
