// The recorder under load ("nothing lost", docs/bag.md "Load test"): bag_load_publisher writes all
// eight topics at 1 kHz from five service processes with the realtime profiles the real services
// use; stork-bag records them (scheduled as `deploy/stork up --record` schedules it); the file is
// checked against the DDS writers' sequence numbers with Stork's own reader. Then the same check
// must fail on a doctored report and on a copy of the file with one sample dropped and another
// duplicated, so a passing check is not a check that cannot fail. The long form is
// `deploy/stork bagload MINUTES`.
#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <thread>

#include <catch2/catch.hpp>

#include "bag_load_check.h"
#include "bag_load_content.h"
#include "mcap_reader.h"
#include "mcap_writer.h"
#include "process.h"

namespace fs = std::filesystem;
using stork::bagload::CheckLoadRecording;
using stork::bagload::LoadCheck;
using stork::bagload::ParsePublisherReport;
using stork::bagload::PublisherReport;

namespace {

const std::string kBin = STORK_BIN_DIR;
constexpr double kSeconds = 12.0;  // 12,000 samples per topic, 96,000 in all

std::string Slurp(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string Table(const LoadCheck& c) {
  std::ostringstream out;
  stork::bagload::PrintLoadCheck(c, out);
  return out.str();
}

/// A copy of `in` in which the sample with write index `drop` of `topic` is missing and the one
/// with index `dup` is there twice (schemas, channels and metadata records copied).
void CopyWithDropAndDuplicate(const std::string& in, const std::string& out, const std::string& topic,
                              std::uint32_t first_seq, std::uint32_t drop, std::uint32_t dup) {
  stork::bag::McapReader r(in);
  REQUIRE(r.ReadSummary());
  stork::bag::McapWriter w(out);
  std::map<std::uint16_t, std::uint16_t> schema_ids, channel_ids;
  for (const auto& [id, s] : r.summary().schemas) schema_ids[id] = w.AddSchema(s.name, s.encoding, s.data);
  int target = -1;  // channel ids start at 0
  for (const auto& [id, c] : r.summary().channels) {
    channel_ids[id] = w.AddChannel(c.topic, c.message_encoding, schema_ids[c.schema_id], c.metadata);
    if (c.topic == topic) target = id;
  }
  REQUIRE(target >= 0);
  r.ReadMessages([&](const stork::bag::Message& m) {
    stork::bag::Message copy = m;
    copy.channel_id = channel_ids.at(m.channel_id);
    const bool mine = m.channel_id == target;
    if (mine && m.sequence - first_seq == drop) return;
    w.Write(copy);
    if (mine && m.sequence - first_seq == dup) w.Write(copy);
  });
  for (const auto& mi : r.summary().metadata_indexes) w.AddMetadata(r.ReadMetadata(mi));
  w.Close();
}

}  // namespace

// Until session 6 this case was [!mayfail]: with best-effort realtime writers (KEEP_LAST 1) a
// stall of the recorder or of a publisher lost samples (a CI run of 13 Dec 2026 lost 11-12 per
// topic in one ~11 ms VM stall). The realtime writers now offer RELIABLE with a 64-deep history,
// so the recorder (a reliable reader) repairs what it missed while the controllers' readers stay
// best effort; under a FIFO-95 15 ms stall every 0.7 s, `deploy/stork bagload 0.5` lost nothing
// in 3 of 3 runs (was 59-153 per per-tick topic). docs/bag.md "Load test".
TEST_CASE("stork-bag under load: all eight topics at 1 kHz with the realtime QoS, nothing lost",
          "[system]") {
  const std::string dir = stork::test::TestLogDir();
  const std::string bag = dir + "/load.mcap";
  const std::string report_file = dir + "/load_report.txt";
  const std::map<std::string, std::string> env = {
      {"STORK_DOMAIN_ID", std::to_string(stork::test::TestDomainId(0))}};
  std::mt19937 rng(20261213);
  const std::uint64_t seed = rng();

  // The recorder as `deploy/stork up --record` runs it (SCHED_FIFO 50 on the service CPUs where
  // permitted, docs/realtime.md), the publisher's five service processes normally scheduled.
  const auto rec_cmd = stork::test::RealtimeCommand(kBin + "/stork-bag", {"record", "-o", bag}, 50, false);
  stork::test::ChildProcess recorder(rec_cmd.path, rec_cmd.args, env, dir + "/load_record");
  {
    stork::test::ChildProcess pub(kBin + "/bag_load_publisher",
                                  {"--duration", std::to_string(kSeconds), "--mode", "realtime",
                                   "--seed", std::to_string(seed), "--report", report_file},
                                  env, dir + "/load_pub");
    const auto rc = pub.WaitExit(std::chrono::seconds(90));
    INFO(pub.Stdout() << pub.Stderr());
    REQUIRE(rc.has_value());
    REQUIRE(*rc == 0);
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const int rec_rc = recorder.Stop(std::chrono::seconds(15));  // SIGTERM: the file is closed
  INFO(recorder.Stdout() << recorder.Stderr());
  REQUIRE(rec_rc == 0);

  const PublisherReport report = ParsePublisherReport(Slurp(report_file));
  REQUIRE(report.topics.size() == stork::bagload::kLoadTopics.size());
  CHECK(report.mode == "realtime");
  CHECK(report.seed == seed);
  const LoadCheck check = CheckLoadRecording(bag, report);
  INFO(Table(check));
  for (const auto& t : check.topics) {
    INFO(t.topic);
    CHECK(t.written == static_cast<std::uint64_t>(kSeconds * 1000));
    CHECK(t.recorded == t.written);
    CHECK(t.missing == 0);
    CHECK(t.duplicates == 0);
    CHECK(t.out_of_range == 0);
    CHECK(t.bad_payload == 0);
    CHECK(t.rec_lost == 0);
    CHECK(t.rec_sample_lost_status == 0);
    // What the realtime services use (deploy/qos/stork_qos.xml): every writer reliable (the
    // per-tick streams and monitors for the recorder only, their other readers are best effort;
    // events and reports for everyone); the recorder's channel says the same.
    CHECK(t.reliability == "reliable");
    CHECK(t.channel_reliability == t.reliability);
  }
  REQUIRE(check.ok);
  CHECK(check.messages == check.written);
  std::printf("summary: bag load: %s", Table(check).c_str());

  // The check fails where it should. (1) A writer that wrote one sample more than the file holds.
  PublisherReport more = report;
  more.topics[0].written += 1;
  more.topics[0].last_seq += 1;
  const LoadCheck c1 = CheckLoadRecording(bag, more);
  CHECK_FALSE(c1.ok);
  CHECK(c1.topics[0].missing == 1);
  CHECK(c1.topics[1].ok);
  // (2) Another seed: every payload is not the one written under its sequence number.
  PublisherReport other = report;
  other.seed = seed + 1;
  const LoadCheck c2 = CheckLoadRecording(bag, other);
  CHECK_FALSE(c2.ok);
  for (const auto& t : c2.topics) CHECK(t.bad_payload == t.written);
  // (3) One sample dropped and another duplicated: the count is right, the check still fails.
  const std::string doctored = dir + "/load_doctored.mcap";
  const auto& sensor = report.topics[0];
  CopyWithDropAndDuplicate(bag, doctored, sensor.topic, static_cast<std::uint32_t>(sensor.first_seq),
                           100, 200);
  const LoadCheck c3 = CheckLoadRecording(doctored, report);
  INFO(Table(c3));
  CHECK_FALSE(c3.ok);
  CHECK(c3.topics[0].recorded == c3.topics[0].written);
  CHECK(c3.topics[0].missing == 1);
  CHECK(c3.topics[0].duplicates == 1);
  REQUIRE_FALSE(c3.topics[0].gaps.empty());
  CHECK(c3.topics[0].gaps[0] == std::make_pair<std::uint64_t, std::uint64_t>(100, 100));
  CHECK(c3.topics[1].ok);
  fs::remove(bag);
  fs::remove(doctored);
}
