// stork-bag against real processes over DDS: record (every sample, SIGINT closes the file, drop
// accounting), SIGKILL + recover, play into a typed subscriber (byte-identical), info/export, the
// command line's errors, and the reference reader (Node + @mcap/core from npm; skipped if absent).
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <catch2/catch.hpp>

#include "bag_metadata.h"
#include "crc32.h"
#include "mcap_reader.h"
#include "mcap_recover.h"

using namespace stork::bag;
namespace fs = std::filesystem;

namespace {

const std::string kBin = STORK_BIN_DIR;
// Each test case has its own DDS domain: parallel runs of other tests do not see our traffic.
constexpr int kDomainRecord = 181;
constexpr int kDomainKill = 182;
constexpr int kDomainPlay = 183;
constexpr int kDomainNode = 184;
constexpr int kDomainFull = 185;
// ctest reports this exit code as "skipped" (SKIP_RETURN_CODE in tests/bag.cmake).
constexpr int kSkipCode = 77;

/// This process's scratch folder, removed when the process exits.
fs::path TempDir() {
  struct Scratch {
    fs::path dir = fs::temp_directory_path() / ("stork_test_bag_" + std::to_string(::getpid()));
    ~Scratch() {
      std::error_code ec;
      fs::remove_all(dir, ec);
    }
  };
  static Scratch scratch;
  fs::create_directories(scratch.dir);
  return scratch.dir;
}

std::string Slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// A child process with stdout+stderr in `log`.
struct Child {
  pid_t pid = -1;
  fs::path log;
};

Child Spawn(const std::vector<std::string>& args, int domain, const fs::path& log) {
  Child c;
  c.log = log;
  c.pid = ::fork();
  if (c.pid == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      ::dup2(fd, 1);
      ::dup2(fd, 2);
    }
    ::setenv("STORK_DOMAIN_ID", std::to_string(domain).c_str(), 1);
    std::vector<char*> argv;
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(argv[0], argv.data());
    std::_Exit(127);
  }
  REQUIRE(c.pid > 0);
  return c;
}

/// Waits up to `timeout_s`; returns the exit code, 128 + signal if killed by one, or -1 on a
/// timeout (the child is then SIGKILLed and reaped).
int Wait(Child& c, double timeout_s) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  for (;;) {
    int status = 0;
    const pid_t r = ::waitpid(c.pid, &status, WNOHANG);
    if (r == c.pid) {
      c.pid = -1;
      return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    }
    if (std::chrono::steady_clock::now() > deadline) {
      ::kill(c.pid, SIGKILL);
      ::waitpid(c.pid, &status, 0);
      c.pid = -1;
      return -1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
}

/// Stops a child still running at the end of a test (by its PID only).
struct Reaper {
  std::vector<Child*> children;
  ~Reaper() {
    for (Child* c : children) {
      if (c->pid > 0) {
        ::kill(c->pid, SIGKILL);
        int status = 0;
        ::waitpid(c->pid, &status, 0);
      }
    }
  }
};

int Run(const std::vector<std::string>& args, int domain, const fs::path& log, double timeout_s = 30) {
  Child c = Spawn(args, domain, log);
  return Wait(c, timeout_s);
}

/// Messages of one topic in log-time order.
std::vector<Message> TopicMessages(McapReader& r, const std::string& topic) {
  std::vector<Message> out;
  ReadOptions o;
  o.channel_ids.emplace();
  for (const auto& [id, c] : r.summary().channels) {
    if (c.topic == topic) o.channel_ids->insert(id);
  }
  if (o.channel_ids->empty()) return out;
  r.ReadMessages([&](const Message& m) { out.push_back(m); }, o);
  return out;
}

std::uint64_t Tick(const Message& m) {  // header.tick: the first field after the encapsulation
  std::uint64_t t = 0;
  if (m.data.size() >= 12) std::memcpy(&t, m.data.data() + 4, 8);
  return t;
}

/// Records `count` samples per topic of bag_test_publisher into `bag`; returns the recorder's log.
std::string RecordPublisher(const fs::path& bag, int domain, int count, const std::string& compression) {
  const fs::path dir = bag.parent_path();
  Child rec = Spawn({kBin + "/stork-bag", "record", "-o", bag.string(), "--compression", compression},
                    domain, dir / (bag.stem().string() + "_record.log"));
  Reaper reaper{{&rec}};
  Child pub = Spawn({kBin + "/bag_test_publisher", "--count", std::to_string(count)}, domain,
                    dir / (bag.stem().string() + "_pub.log"));
  reaper.children.push_back(&pub);
  const int pub_rc = Wait(pub, 40);
  INFO(Slurp(dir / (bag.stem().string() + "_pub.log")));
  REQUIRE(pub_rc == 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  ::kill(rec.pid, SIGINT);
  const int rec_rc = Wait(rec, 15);
  const std::string log = Slurp(dir / (bag.stem().string() + "_record.log"));
  INFO(log);
  REQUIRE(rec_rc == 0);
  return log;
}

}  // namespace

TEST_CASE("stork-bag record receives every sample and SIGINT closes the file", "[system]") {
  const fs::path dir = TempDir();
  const fs::path bag = dir / "record.mcap";
  const int n = 2000;  // 2 s at 1 kHz, two topics
  const std::string log = RecordPublisher(bag, kDomainRecord, n, "zstd");
  CHECK(log.find("stork/sensor_data") != std::string::npos);

  McapReader r(bag.string());
  REQUIRE(r.ReadSummary());  // closed properly: footer, summary
  REQUIRE_NOTHROW(r.Scan({}));  // data-section CRC checked
  for (const std::string topic : {"stork/sensor_data", "stork/joint_command"}) {
    INFO(topic);
    const auto msgs = TopicMessages(r, topic);
    REQUIRE(msgs.size() == static_cast<std::size_t>(n));
    for (int k = 0; k < n; ++k) {
      REQUIRE(Tick(msgs[k]) == static_cast<std::uint64_t>(k));
      REQUIRE(msgs[k].sequence == static_cast<std::uint32_t>(k + 1));  // writer sequence numbers
      REQUIRE(msgs[k].data.size() >= 4);
      REQUIRE(msgs[k].data[1] == 1);  // CDR little-endian encapsulation kept
    }
  }
  // Schemas and channel metadata.
  for (const auto& [id, c] : r.summary().channels) {
    INFO(c.topic);
    CHECK(c.message_encoding == "cdr");
    CHECK(c.metadata.at("reliability") == "reliable");
    CHECK(c.metadata.at("durability") == "volatile");
    CHECK(c.metadata.count("history") == 1);
    const Schema& s = r.summary().schemas.at(c.schema_id);
    CHECK(s.encoding == "omgidl");
    CHECK(s.name == c.metadata.at("dds_type"));
    const std::string text(s.data.begin(), s.data.end());
    CHECK(text.find("struct MsgHeader") != std::string::npos);
    CHECK(text.find("#include") == std::string::npos);
  }
  // Drop accounting in the metadata: received = sent = writer sequence numbers, none lost.
  bool found = false;
  for (const auto& mi : r.summary().metadata_indexes) {
    if (mi.name != kRecordingMetadataName) continue;
    found = true;
    const auto counts = ParseRecordingMetadata(r.ReadMetadata(mi));
    for (const std::string topic : {"stork/sensor_data", "stork/joint_command"}) {
      INFO(topic);
      REQUIRE(counts.count(topic) == 1);
      CHECK(counts.at(topic).received == static_cast<std::uint64_t>(n));
      CHECK(counts.at(topic).sent == static_cast<std::uint64_t>(n));
      CHECK(counts.at(topic).lost == 0);
      CHECK(counts.at(topic).before_start == 0);
      CHECK(counts.at(topic).writers == 1);
    }
  }
  CHECK(found);

  // info: per-topic counts and drops.
  REQUIRE(Run({kBin + "/stork-bag", "info", bag.string()}, kDomainRecord, dir / "info.log") == 0);
  const std::string info = Slurp(dir / "info.log");
  INFO(info);
  CHECK(info.find("stork::msg::SensorData") != std::string::npos);
  CHECK(info.find("2000 of 2000 received, 0 lost") != std::string::npos);
  CHECK(info.find("zstd") != std::string::npos);

  // export: one CSV per topic with flattened field names.
  const fs::path csv_dir = dir / "csv";
  REQUIRE(Run({kBin + "/stork-bag", "export", bag.string(), "-o", csv_dir.string()}, kDomainRecord,
              dir / "export.log") == 0);
  std::ifstream csv(csv_dir / "stork_sensor_data.csv");
  std::string header;
  std::getline(csv, header);
  CHECK(header.rfind("log_time_ns,publish_time_ns,sequence,header.tick,", 0) == 0);
  CHECK(header.find(",joint_position[0],") != std::string::npos);
  CHECK(header.find(",imu.orientation.w,") != std::string::npos);
  CHECK(header.find(",foot_wrench[1].torque.z") != std::string::npos);
  std::string row;
  int rows = 0;
  std::string row_k5;
  while (std::getline(csv, row)) {
    if (rows == 5) row_k5 = row;
    ++rows;
  }
  CHECK(rows == n);
  // tick 5: joint_position[1] = 5 * 0.001 + 1
  CHECK(row_k5.find(",5,5000000,") != std::string::npos);
  CHECK(row_k5.find(",1.0049999999999999,") != std::string::npos);
}

TEST_CASE("after SIGKILL every complete chunk is readable and recover rewrites a summary",
          "[system]") {
  const fs::path dir = TempDir();
  const fs::path bag = dir / "killed.mcap";
  Child rec = Spawn({kBin + "/stork-bag", "record", "-o", bag.string(), "--chunk-age", "0.1"},
                    kDomainKill, dir / "killed_record.log");
  Reaper reaper{{&rec}};
  Child pub = Spawn({kBin + "/bag_test_publisher", "--count", "4000"}, kDomainKill, dir / "killed_pub.log");
  reaper.children.push_back(&pub);
  // Wait until the recorder has written a good part of the stream, then kill it.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (std::chrono::steady_clock::now() < deadline &&
         (!fs::exists(bag) || fs::file_size(bag) < 150'000)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  REQUIRE(fs::file_size(bag) >= 150'000);
  ::kill(rec.pid, SIGKILL);
  CHECK(Wait(rec, 5) == 128 + SIGKILL);
  ::kill(pub.pid, SIGTERM);
  Wait(pub, 5);
  std::system("fastdds shm clean > /dev/null 2>&1");

  {
    McapReader r(bag.string());
    CHECK_THROWS_WITH(r.ReadSummary(), Catch::Contains("recover"));
    std::uint64_t streamed = 0;
    ScanVisitor v;
    v.message = [&](const Message&) { ++streamed; };
    CHECK_THROWS_AS(r.Scan(v), McapError);  // no Data End
    CHECK(streamed > 500);
  }
  const fs::path fixed = dir / "killed.recovered.mcap";
  REQUIRE(Run({kBin + "/stork-bag", "recover", bag.string()}, kDomainKill, dir / "recover.log") == 0);
  INFO(Slurp(dir / "recover.log"));
  McapReader r(fixed.string());
  REQUIRE(r.ReadSummary());
  REQUIRE_NOTHROW(r.Scan({}));
  for (const std::string topic : {"stork/sensor_data", "stork/joint_command"}) {
    INFO(topic);
    const auto msgs = TopicMessages(r, topic);
    REQUIRE(msgs.size() > 250);
    for (std::size_t k = 0; k < msgs.size(); ++k) REQUIRE(Tick(msgs[k]) == k);  // a gapless prefix
  }
  CHECK(Run({kBin + "/stork-bag", "info", fixed.string()}, kDomainKill, dir / "info_fixed.log") == 0);
}

TEST_CASE("stork-bag play: typed subscribers receive byte-identical samples", "[system]") {
  const fs::path dir = TempDir();
  const fs::path bag = dir / "play.mcap";
  const int n = 500;
  RecordPublisher(bag, kDomainPlay, n, "lz4");

  Child sub = Spawn({kBin + "/bag_typed_subscriber", "--count", std::to_string(n), "--timeout", "30",
                     "--out", (dir / "received.bin").string()},
                    kDomainPlay, dir / "sub.log");
  Reaper reaper{{&sub}};
  const auto t0 = std::chrono::steady_clock::now();
  REQUIRE(Run({kBin + "/stork-bag", "play", bag.string(), "--wait-readers", "1"}, kDomainPlay,
              dir / "play.log", 40) == 0);
  const double play_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const int sub_rc = Wait(sub, 20);
  INFO(Slurp(dir / "play.log") << Slurp(dir / "sub.log"));
  REQUIRE(sub_rc == 0);
  CHECK(play_s > 0.45);  // the recorded 0.5 s of timing was kept (not a burst)

  // What the subscriber re-serialized from its typed samples equals the recorded bytes.
  const std::string bin = Slurp(dir / "received.bin");
  std::map<int, std::vector<Bytes>> got;
  for (std::size_t p = 0; p + 5 <= bin.size();) {
    const int topic = static_cast<unsigned char>(bin[p]);
    std::uint32_t len = 0;
    std::memcpy(&len, bin.data() + p + 1, 4);
    REQUIRE(p + 5 + len <= bin.size());
    got[topic].emplace_back(bin.begin() + static_cast<std::ptrdiff_t>(p + 5),
                            bin.begin() + static_cast<std::ptrdiff_t>(p + 5 + len));
    p += 5 + len;
  }
  McapReader r(bag.string());
  REQUIRE(r.ReadSummary());
  const std::vector<std::string> topics = {"stork/sensor_data", "stork/joint_command"};
  for (int t = 0; t < 2; ++t) {
    INFO(topics[t]);
    const auto msgs = TopicMessages(r, topics[t]);
    REQUIRE(msgs.size() == static_cast<std::size_t>(n));
    REQUIRE(got[t].size() == msgs.size());
    for (std::size_t k = 0; k < msgs.size(); ++k) REQUIRE(got[t][k] == msgs[k].data);
  }

  // --start/--end/--topics select a window.
  Child sub2 = Spawn({kBin + "/bag_typed_subscriber", "--count", "1000000", "--timeout", "4", "--out",
                      (dir / "received2.bin").string()},
                     kDomainPlay, dir / "sub2.log");
  reaper.children.push_back(&sub2);
  REQUIRE(Run({kBin + "/stork-bag", "play", bag.string(), "--wait-readers", "1", "--topics",
               "stork/joint_command", "--start", "0.1", "--end", "0.2", "--rate", "4"},
              kDomainPlay, dir / "play2.log", 30) == 0);
  Wait(sub2, 10);
  const std::string sub2_log = Slurp(dir / "sub2.log");
  INFO(sub2_log);
  CHECK(sub2_log.find("received stork/sensor_data 0") != std::string::npos);
  const auto p = sub2_log.find("received stork/joint_command ");
  REQUIRE(p != std::string::npos);
  const int window = std::atoi(sub2_log.c_str() + p + std::strlen("received stork/joint_command "));
  CHECK(window >= 90);
  CHECK(window <= 110);
}

TEST_CASE("stork-bag command line: --help works and bad input exits 2", "[system]") {
  const fs::path dir = TempDir();
  const std::string bag = kBin + "/stork-bag";
  CHECK(Run({bag, "--help"}, kDomainRecord, dir / "h.log") == 0);
  for (const char* sub : {"record", "play", "info", "export", "recover"}) {
    INFO(sub);
    CHECK(Run({bag, sub, "--help"}, kDomainRecord, dir / "h.log") == 0);
    CHECK(Slurp(dir / "h.log").find("--help") != std::string::npos);
  }
  const std::string some_file = (dir / "h.log").string();
  const std::vector<std::vector<std::string>> bad = {
      {bag},
      {bag, "frobnicate"},
      {bag, "record", "--bogus"},
      {bag, "record", "--compression", "gzip"},
      {bag, "record", "--duration", "abc"},
      {bag, "record", "--duration", "-1"},
      {bag, "record", "-o"},
      {bag, "play"},
      {bag, "play", some_file, "--rate", "0"},
      {bag, "play", some_file, "--rate", "fast"},
      {bag, "play", some_file, "--start", "2", "--end", "1"},
      {bag, "play", (dir / "missing.mcap").string()},
      {bag, "info"},
      {bag, "export", some_file},
      {bag, "recover"},
  };
  for (const auto& args : bad) {
    std::string line;
    for (const auto& a : args) line += a + " ";
    INFO(line);
    CHECK(Run(args, kDomainRecord, dir / "bad.log") == 2);
    CHECK_FALSE(Slurp(dir / "bad.log").empty());
  }
  // Not an MCAP file / unwritable output: a clear error, exit 1.
  CHECK(Run({bag, "info", some_file}, kDomainRecord, dir / "e.log") == 1);
  CHECK(Slurp(dir / "e.log").find("not an MCAP file") != std::string::npos);
  CHECK(Run({bag, "record", "-o", "/nonexistent-dir/x.mcap", "--duration", "1"}, kDomainRecord,
            dir / "e2.log") == 1);
  CHECK(Slurp(dir / "e2.log").find("cannot create") != std::string::npos);
  // Disk full: /dev/full refuses every write with ENOSPC.
  CHECK(Run({bag, "record", "-o", "/dev/full", "--duration", "1"}, kDomainRecord, dir / "e3.log") == 1);
  CHECK(Slurp(dir / "e3.log").find("No space left on device") != std::string::npos);
}

TEST_CASE("the reference implementation (@mcap/core) reads Stork's files", "[system]") {
  const fs::path prefix = STORK_BAG_NPM_PREFIX;
  if (std::system("node --version > /dev/null 2>&1") != 0) {
    std::printf("SKIPPED: node is not installed\n");
    std::exit(kSkipCode);
  }
  if (!fs::exists(prefix / "node_modules/@mcap/core/package.json")) {
    std::printf("SKIPPED: @mcap/core is not installed; run: npm install --prefix %s @mcap/core@2 "
                "@mcap/support@1 @foxglove/omgidl-parser@1 @foxglove/omgidl-serialization@1\n",
                prefix.c_str());
    std::exit(kSkipCode);
  }
  const fs::path dir = TempDir();
  const fs::path zstd_bag = dir / "node_zstd.mcap";
  RecordPublisher(zstd_bag, kDomainNode, 300, "zstd");
  // The same messages in lz4 and uncompressed chunks (recover re-chunks with a given compression).
  RecoverMcap(zstd_bag.string(), (dir / "node_lz4.mcap").string(), Compression::kLz4);
  RecoverMcap(zstd_bag.string(), (dir / "node_none.mcap").string(), Compression::kNone);
  const bool have_support = fs::exists(prefix / "node_modules/@mcap/support/package.json");

  for (const char* name : {"node_none.mcap", "node_zstd.mcap", "node_lz4.mcap"}) {
    INFO(name);
    const fs::path file = dir / name;
    if (std::string(name) != "node_none.mcap" && !have_support) {
      WARN("@mcap/support absent: compressed chunks not checked with the reference reader");
      continue;
    }
    const fs::path out = dir / (std::string(name) + ".json");
    const std::string cmd = "node '" + std::string(STORK_BAG_NODE_SCRIPT) + "' '" + prefix.string() +
                            "' '" + file.string() + "' > '" + out.string() + "' 2>&1";
    REQUIRE(std::system(cmd.c_str()) == 0);
    const std::string json = Slurp(out);
    INFO(json);
    REQUIRE(json.find("\"ok\":true") != std::string::npos);
    CHECK(json.find("\"data_end\":true") != std::string::npos);
    CHECK(json.find("\"stream_done\":true") != std::string::npos);

    McapReader r(file.string());
    REQUIRE(r.ReadSummary());
    for (const auto& [id, c] : r.summary().channels) {
      const Schema& s = r.summary().schemas.at(c.schema_id);
      std::ostringstream ch;
      ch << "{\"id\":" << id << ",\"topic\":\"" << c.topic << "\",\"message_encoding\":\"cdr\","
         << "\"schema_id\":" << c.schema_id << ",";
      CHECK(json.find(ch.str()) != std::string::npos);
      std::ostringstream sc;
      sc << "{\"id\":" << s.id << ",\"name\":\"" << s.name << "\",\"encoding\":\"omgidl\","
         << "\"data_length\":" << s.data.size() << ",";
      CHECK(json.find(sc.str()) != std::string::npos);
      // Count, bytes and per-message CRCs as Stork's reader sees them, in both of node's readers.
      std::uint64_t count = 0, bytes = 0;
      std::uint32_t crc_sum = 0;
      ReadOptions o;
      o.channel_ids = std::set<std::uint16_t>{id};
      r.ReadMessages(
          [&](const Message& m) {
            ++count;
            bytes += m.data.size();
            crc_sum += Crc32(m.data.data(), m.data.size());
          },
          o);
      CHECK(count == 300);
      std::ostringstream stats;
      stats << "\"" << id << "\":{\"count\":" << count << ",\"bytes\":" << bytes
            << ",\"crc_sum\":" << crc_sum << "}";
      const auto indexed = json.find("\"indexed\":");
      const auto streamed = json.find("\"streamed\":");
      REQUIRE(indexed != std::string::npos);
      REQUIRE(streamed != std::string::npos);
      CHECK(json.find(stats.str(), indexed) < streamed);
      CHECK(json.find(stats.str(), streamed) != std::string::npos);
    }
    // Foxglove's OMG IDL parser + CDR reader decode every message with the schema text.
    if (fs::exists(prefix / "node_modules/@foxglove/omgidl-serialization/package.json")) {
      for (const auto& [id, c] : r.summary().channels) {
        std::ostringstream d;
        d << "\"" << id << "\":{\"decoded\":300,\"first_tick\":0,\"last_tick\":299}";
        CHECK(json.find(d.str(), json.find("\"foxglove_decode\":")) != std::string::npos);
      }
    } else {
      WARN("@foxglove/omgidl-serialization absent: schemas not decoded with Foxglove's parser");
    }
    std::ostringstream st;
    st << "\"message_count\":" << r.summary().statistics->message_count;
    CHECK(json.find(st.str()) != std::string::npos);
  }
}

TEST_CASE("stork-bag record: an unwritable path and a full disk end with a clear error and a "
          "readable file of what was written",
          "[system]") {
  const fs::path dir = TempDir();
  // Unwritable path: exit 1 before DDS starts, naming the path.
  const fs::path bad = dir / "no_such_dir" / "x.mcap";
  CHECK(Run({kBin + "/stork-bag", "record", "-o", bad.string()}, kDomainFull, dir / "bad.log", 20) == 1);
  const std::string bad_log = Slurp(dir / "bad.log");
  INFO(bad_log);
  CHECK(bad_log.find("cannot create " + bad.string()) != std::string::npos);
  // /dev/full: the first write fails with ENOSPC, exit 1.
  CHECK(Run({kBin + "/stork-bag", "record", "-o", "/dev/full"}, kDomainFull, dir / "devfull.log", 20) == 1);
  const std::string full_log = Slurp(dir / "devfull.log");
  INFO(full_log);
  CHECK(full_log.find("No space left on device") != std::string::npos);

  // A 384 KiB tmpfs filled mid-recording (needs mount permission; skipped without it).
  const fs::path mnt = dir / "small";
  fs::create_directories(mnt);
  const std::string mount = "mount -t tmpfs -o size=384k tmpfs '" + mnt.string() + "' 2>/dev/null";
  if (std::system(mount.c_str()) != 0) {
    WARN("cannot mount a tmpfs here: the disk-full-mid-recording part is skipped");
    return;
  }
  struct Unmount {
    std::string dir;
    ~Unmount() { std::system(("umount '" + dir + "'").c_str()); }
  } unmount{mnt.string()};
  const fs::path bag = mnt / "full.mcap";
  Child rec = Spawn({kBin + "/stork-bag", "record", "-o", bag.string(), "--compression", "none",
                     "--chunk-size", "32768", "--chunk-age", "0.05"},
                    kDomainFull, dir / "full_record.log");
  Reaper reaper{{&rec}};
  Child pub = Spawn({kBin + "/bag_test_publisher", "--count", "3000"}, kDomainFull, dir / "full_pub.log");
  reaper.children.push_back(&pub);
  const int rec_rc = Wait(rec, 30);  // ends by itself when the disk is full
  Wait(pub, 30);
  const std::string log = Slurp(dir / "full_record.log");
  INFO(log);
  CHECK(rec_rc == 1);
  CHECK(log.find("No space left on device") != std::string::npos);
  // What was written is readable: recover (to a disk with space) salvages complete chunks.
  const fs::path fixed = dir / "full.recovered.mcap";
  REQUIRE(Run({kBin + "/stork-bag", "recover", bag.string(), "-o", fixed.string()}, kDomainFull,
              dir / "full_recover.log") == 0);
  McapReader r(fixed.string());
  REQUIRE(r.ReadSummary());
  const auto msgs = TopicMessages(r, "stork/sensor_data");
  CHECK(msgs.size() > 100);     // 384 KiB hold several hundred samples ...
  CHECK(msgs.size() < 3000u);   // ... but not all of them
  for (std::size_t k = 0; k < msgs.size(); ++k) {
    REQUIRE(Tick(msgs[k]) == k);  // a gap-free prefix
  }
}
