#include "recorder.h"

#include <algorithm>
#include <chrono>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/rtps/writer/WriterDiscoveryInfo.h>
#include <spdlog/spdlog.h>

#include "bag_metadata.h"
#include "dds/qos.h"
#include "dds/security.h"
#include "idl.h"
#include "mcap_writer.h"
#include "raw_type.h"

namespace fdds = eprosima::fastdds::dds;
using eprosima::fastrtps::types::ReturnCode_t;

namespace stork::bag {
namespace {

std::uint64_t WallNs() {
  return static_cast<std::uint64_t>(std::chrono::duration_cast<std::chrono::nanoseconds>(
                                        std::chrono::system_clock::now().time_since_epoch())
                                        .count());
}

struct Discovered {
  std::string topic;
  std::string type;
  bool keyed = false;
  fdds::ReliabilityQosPolicyKind reliability = fdds::BEST_EFFORT_RELIABILITY_QOS;
  fdds::DurabilityQosPolicyKind durability = fdds::VOLATILE_DURABILITY_QOS;
  std::int64_t deadline_ns = -1;  // -1: infinite
  fdds::LivelinessQosPolicyKind liveliness = fdds::AUTOMATIC_LIVELINESS_QOS;
  std::int64_t liveliness_lease_ns = -1;  // -1: infinite
};

const char* LivelinessName(fdds::LivelinessQosPolicyKind k) {
  switch (k) {
    case fdds::MANUAL_BY_PARTICIPANT_LIVELINESS_QOS:
      return "manual_by_participant";
    case fdds::MANUAL_BY_TOPIC_LIVELINESS_QOS:
      return "manual_by_topic";
    default:
      return "automatic";
  }
}

const char* ReliabilityName(fdds::ReliabilityQosPolicyKind k) {
  return k == fdds::RELIABLE_RELIABILITY_QOS ? "reliable" : "best_effort";
}

const char* DurabilityName(fdds::DurabilityQosPolicyKind k) {
  switch (k) {
    case fdds::TRANSIENT_LOCAL_DURABILITY_QOS:
      return "transient_local";
    case fdds::TRANSIENT_DURABILITY_QOS:
      return "transient";
    case fdds::PERSISTENT_DURABILITY_QOS:
      return "persistent";
    default:
      return "volatile";
  }
}

struct Pending {
  std::uint16_t channel;
  std::uint32_t sequence;
  std::uint64_t log_time;
  std::uint64_t publish_time;
  std::vector<std::uint8_t> bytes;
};

/// Samples handed from DDS threads to the writing thread.
class SampleQueue {
 public:
  void Push(Pending p) {
    std::lock_guard<std::mutex> lock(mutex_);
    q_.push_back(std::move(p));
  }
  std::deque<Pending> Drain() {
    std::lock_guard<std::mutex> lock(mutex_);
    std::deque<Pending> out;
    out.swap(q_);
    return out;
  }

 private:
  std::mutex mutex_;
  std::deque<Pending> q_;
};

/// One recorded topic: its raw reader, listener and sequence-number accounting.
class TopicRecorder : public fdds::DataReaderListener {
 public:
  TopicRecorder(std::string topic, std::uint16_t channel, SampleQueue& queue)
      : topic_(std::move(topic)), channel_(channel), queue_(queue) {}

  void on_data_available(fdds::DataReader* reader) override {
    RawSample sample;
    fdds::SampleInfo info;
    while (reader->take_next_sample(&sample, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      const std::uint64_t now = WallNs();
      const auto seq = static_cast<std::uint64_t>(info.sample_identity.sequence_number().to64long());
      std::ostringstream guid;
      guid << info.sample_identity.writer_guid();
      {
        std::lock_guard<std::mutex> lock(mutex_);
        WriterCount& w = writers_[guid.str()];
        if (w.received == 0) {
          w.first = w.last = seq;
        } else {
          w.first = std::min(w.first, seq);
          w.last = std::max(w.last, seq);
        }
        ++w.received;
      }
      const std::int64_t src = info.source_timestamp.to_ns();
      queue_.Push(Pending{channel_, static_cast<std::uint32_t>(seq), now,
                          src > 0 ? static_cast<std::uint64_t>(src) : now, std::move(sample.bytes)});
      sample.bytes.clear();
    }
  }

  void on_sample_lost(fdds::DataReader*, const fdds::SampleLostStatus& status) override {
    sample_lost_.store(static_cast<std::uint64_t>(status.total_count));
  }

  TopicCounts Counts() const {
    std::lock_guard<std::mutex> lock(mutex_);
    TopicCounts c;
    c.writers = writers_.size();
    for (const auto& [guid, w] : writers_) {
      c.received += w.received;
      c.sent += w.last - w.first + 1;
      c.before_start += w.first - 1;
    }
    c.lost = c.sent >= c.received ? c.sent - c.received : 0;
    c.sample_lost_status = sample_lost_.load();
    return c;
  }

  const std::string& topic() const { return topic_; }
  fdds::DataReader* reader = nullptr;
  fdds::Topic* dds_topic = nullptr;

 private:
  struct WriterCount {
    std::uint64_t first = 0;
    std::uint64_t last = 0;
    std::uint64_t received = 0;
  };
  std::string topic_;
  std::uint16_t channel_;
  SampleQueue& queue_;
  mutable std::mutex mutex_;
  std::map<std::string, WriterCount> writers_;
  std::atomic<std::uint64_t> sample_lost_{0};
};

/// Discovery callbacks only queue what they saw; readers are created in the main loop.
class DiscoveryListener : public fdds::DomainParticipantListener {
 public:
  void on_publisher_discovery(fdds::DomainParticipant*,
                              eprosima::fastrtps::rtps::WriterDiscoveryInfo&& info) override {
    if (info.status != eprosima::fastrtps::rtps::WriterDiscoveryInfo::DISCOVERED_WRITER) return;
    Discovered d;
    d.topic = info.info.topicName().to_string();
    d.type = info.info.typeName().to_string();
    d.keyed = info.info.topicKind() == eprosima::fastrtps::rtps::WITH_KEY;
    d.reliability = info.info.m_qos.m_reliability.kind;
    d.durability = info.info.m_qos.m_durability.kind;
    const auto& period = info.info.m_qos.m_deadline.period;
    if (period != eprosima::fastrtps::c_TimeInfinite) d.deadline_ns = period.to_ns();
    d.liveliness = info.info.m_qos.m_liveliness.kind;
    const auto& lease = info.info.m_qos.m_liveliness.lease_duration;
    if (lease != eprosima::fastrtps::c_TimeInfinite) d.liveliness_lease_ns = lease.to_ns();
    std::lock_guard<std::mutex> lock(mutex_);
    found_.push_back(std::move(d));
  }
  std::vector<Discovered> Take() {
    std::lock_guard<std::mutex> lock(mutex_);
    std::vector<Discovered> out;
    out.swap(found_);
    return out;
  }

 private:
  std::mutex mutex_;
  std::vector<Discovered> found_;
};

class Recorder {
 public:
  explicit Recorder(const RecordOptions& options) : options_(options) {
    McapWriterOptions wo;
    wo.compression = options.compression;
    wo.chunk_size = options.chunk_size;
    writer_ = std::make_unique<McapWriter>(options.output, wo);  // throws on an unwritable path
    wanted_.insert(options.topics.begin(), options.topics.end());

    stork::dds::LoadQosProfiles(stork::dds::ResolveQosFile(options.qos_file));
    const int domain = stork::dds::ResolveDomainId();
    // StatusMask: everything except data_on_readers, which would swallow on_data_available.
    fdds::StatusMask mask = fdds::StatusMask::all();
    mask >> fdds::StatusMask::data_on_readers();
    // The common participant QoS (dds/security.h): the lockstep profile plus, with STORK_SECURE=1,
    // the DDS-Security properties of the stork-bag identity (it may subscribe to every topic).
    const stork::dds::SecurityConfig security = stork::dds::ResolveSecurity("stork-bag");
    const fdds::DomainParticipantQos qos =
        stork::dds::ParticipantQos(stork::dds::Mode::kLockstep, "stork-bag");
    participant_ = fdds::DomainParticipantFactory::get_instance()->create_participant(
        static_cast<fdds::DomainId_t>(domain), qos, &discovery_, mask);
    if (participant_ == nullptr) {
      throw std::runtime_error(
          security.enabled ? "cannot create the DDS participant with DDS-Security identity " +
                                 security.identity + " from " + security.dir +
                                 " (Fast DDS rejected the certificates, governance or permissions)"
                           : std::string("cannot create the DDS participant"));
    }
    if (security.enabled) {
      spdlog::info("DDS-Security on: identity {} from {}", security.identity, security.dir);
    }
    subscriber_ = participant_->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
    if (subscriber_ == nullptr) throw std::runtime_error("cannot create a DDS subscriber");
    start_ns_ = WallNs();
    spdlog::info("recording domain {} to {} ({}){}", domain, options.output,
                 options.compression == Compression::kNone ? "uncompressed"
                                                           : CompressionName(options.compression),
                 wanted_.empty() ? ", all topics" : "");
  }

  ~Recorder() { Shutdown(); }

  /// One turn of the main loop: new readers, queued samples to the file, chunk aging.
  void Poll() {
    for (const Discovered& d : discovery_.Take()) AddTopic(d);
    for (Pending& p : queue_.Drain()) {
      writer_->Write(p.channel, p.sequence, p.log_time, p.publish_time, p.bytes.data(), p.bytes.size());
    }
    const std::uint64_t open = writer_->open_chunk_start_time();
    if (open != 0 && WallNs() - open > static_cast<std::uint64_t>(options_.chunk_max_age_s * 1e9)) {
      writer_->FlushChunk();
    }
  }

  /// Stops the readers, writes what is queued, the accounting and the summary.
  void Finish() {
    StopReaders();
    for (Pending& p : queue_.Drain()) {
      writer_->Write(p.channel, p.sequence, p.log_time, p.publish_time, p.bytes.data(), p.bytes.size());
    }
    std::map<std::string, TopicCounts> counts;
    for (const auto& t : topics_) counts[t->topic()] = t->Counts();
    writer_->AddMetadata(MakeRecordingMetadata(counts, start_ns_, WallNs()));
    writer_->Close();
    PrintCounts(counts);
  }

  void Shutdown() {
    StopReaders();
    if (participant_ != nullptr) {
      participant_->delete_contained_entities();
      fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
      participant_ = nullptr;
    }
  }

  void PrintCounts(const std::map<std::string, TopicCounts>& counts) const {
    std::printf("%-32s %10s %10s %8s %8s\n", "topic", "received", "sent", "lost", "writers");
    for (const auto& [topic, c] : counts) {
      std::printf("%-32s %10llu %10llu %8llu %8llu\n", topic.c_str(),
                  static_cast<unsigned long long>(c.received), static_cast<unsigned long long>(c.sent),
                  static_cast<unsigned long long>(c.lost), static_cast<unsigned long long>(c.writers));
    }
    std::printf("%llu messages in %s\n", static_cast<unsigned long long>(writer_->message_count()),
                options_.output.c_str());
    std::fflush(stdout);
  }

 private:
  void StopReaders() {
    for (auto& t : topics_) {
      if (t->reader != nullptr) {
        t->reader->set_listener(nullptr);
        subscriber_->delete_datareader(t->reader);
        t->reader = nullptr;
      }
    }
  }

  void AddTopic(const Discovered& d) {
    if (!wanted_.empty() && wanted_.count(d.topic) == 0) return;
    if (known_.count(d.topic) != 0) {
      if (known_[d.topic] != d.type) {
        spdlog::warn("{}: a writer with type {} ignored (recording type {})", d.topic, d.type,
                     known_[d.topic]);
      }
      return;
    }
    known_[d.topic] = d.type;
    if (participant_->find_type(d.type).empty()) {
      fdds::TypeSupport type(new RawPubSubType(d.type, d.keyed));
      if (type.register_type(participant_) != ReturnCode_t::RETCODE_OK) {
        spdlog::error("{}: cannot register raw type {}", d.topic, d.type);
        return;
      }
    }
    fdds::Topic* topic = participant_->create_topic(d.topic, d.type, fdds::TOPIC_QOS_DEFAULT);
    if (topic == nullptr) {
      spdlog::error("{}: cannot create topic (type {})", d.topic, d.type);
      return;
    }

    // Schema: the self-contained IDL of Stork's own types; unknown types get an empty schema
    // (encoding "", no data) that still names the type.
    const std::string idl = IdlCatalog::Embedded().SelfContained(d.type);
    const std::uint16_t schema =
        idl.empty() ? writer_->AddSchema(d.type, "", {})
                    : writer_->AddSchema(d.type, "omgidl", Bytes(idl.begin(), idl.end()));
    StringMap meta = {{"dds_type", d.type},
                      {"reliability", ReliabilityName(d.reliability)},
                      {"durability", DurabilityName(d.durability)},
                      {"history", "unknown (not announced by DDS discovery)"},
                      {"topic_kind", d.keyed ? "with_key" : "no_key"},
                      {"liveliness", LivelinessName(d.liveliness)}};
    if (d.deadline_ns >= 0) meta["deadline_ns"] = std::to_string(d.deadline_ns);
    if (d.liveliness_lease_ns >= 0) {
      meta["liveliness_lease_ns"] = std::to_string(d.liveliness_lease_ns);
    }
    const std::uint16_t channel = writer_->AddChannel(d.topic, "cdr", schema, meta);

    // The reader matches the writer's reliability and (up to transient-local) durability and
    // keeps everything: the QoS is derived from discovery, so it is set here and not in XML.
    fdds::DataReaderQos qos = fdds::DATAREADER_QOS_DEFAULT;
    qos.reliability().kind = d.reliability;
    qos.durability().kind = d.durability == fdds::VOLATILE_DURABILITY_QOS
                                ? fdds::VOLATILE_DURABILITY_QOS
                                : fdds::TRANSIENT_LOCAL_DURABILITY_QOS;
    qos.history().kind = fdds::KEEP_ALL_HISTORY_QOS;
    qos.resource_limits().max_samples = 100000;
    qos.resource_limits().max_instances = 100;
    qos.resource_limits().max_samples_per_instance = 100000;
    qos.resource_limits().allocated_samples = 64;
    qos.endpoint().history_memory_policy =
        eprosima::fastrtps::rtps::DYNAMIC_REUSABLE_MEMORY_MODE;
    qos.expects_inline_qos(true);  // keyed topics: the instance handle arrives inline

    auto rec = std::make_unique<TopicRecorder>(d.topic, channel, queue_);
    fdds::StatusMask reader_mask = fdds::StatusMask::data_available();
    reader_mask << fdds::StatusMask::sample_lost();
    rec->reader = subscriber_->create_datareader(topic, qos, rec.get(), reader_mask);
    if (rec->reader == nullptr) {
      spdlog::error("{}: cannot create a reader", d.topic);
      return;
    }
    rec->dds_topic = topic;
    spdlog::info("recording {} ({}, {})", d.topic, d.type, ReliabilityName(d.reliability));
    topics_.push_back(std::move(rec));
  }

  RecordOptions options_;
  std::unique_ptr<McapWriter> writer_;
  std::set<std::string> wanted_;
  std::map<std::string, std::string> known_;
  DiscoveryListener discovery_;
  SampleQueue queue_;
  std::vector<std::unique_ptr<TopicRecorder>> topics_;
  fdds::DomainParticipant* participant_ = nullptr;
  fdds::Subscriber* subscriber_ = nullptr;
  std::uint64_t start_ns_ = 0;
};

}  // namespace

int RunRecord(const RecordOptions& options, const std::atomic<bool>& stop) {
  std::unique_ptr<Recorder> rec;
  try {
    rec = std::make_unique<Recorder>(options);
  } catch (const std::exception& e) {
    spdlog::error("record: {}", e.what());
    return 1;
  }
  const auto t0 = std::chrono::steady_clock::now();
  try {
    while (!stop.load()) {
      rec->Poll();
      if (options.duration_s > 0 &&
          std::chrono::steady_clock::now() - t0 >= std::chrono::duration<double>(options.duration_s)) {
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    rec->Finish();
  } catch (const std::exception& e) {
    spdlog::error("record: {} (what was written before stays readable: complete chunks can be"
                  " salvaged with `stork-bag recover {}`)", e.what(), options.output);
    rec->Shutdown();
    return 1;
  }
  rec->Shutdown();
  return 0;
}

}  // namespace stork::bag
