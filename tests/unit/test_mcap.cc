// stork_mcap and the IDL/CDR decoder: round trips, CRCs, indexes, truncation and recovery.
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include <catch2/catch.hpp>
#include <fastdds/rtps/common/SerializedPayload.h>
#include <sensor_dataPubSubTypes.h>

#include "crc32.h"
#include "idl.h"
#include "mcap_reader.h"
#include "mcap_recover.h"
#include "mcap_writer.h"

using namespace stork::bag;
namespace fs = std::filesystem;

namespace {

/// This process's scratch folder, removed when the process exits.
fs::path TempDir() {
  struct Scratch {
    fs::path dir = fs::temp_directory_path() / ("stork_test_mcap_" + std::to_string(::getpid()));
    ~Scratch() {
      std::error_code ec;
      fs::remove_all(dir, ec);
    }
  };
  static Scratch scratch;
  fs::create_directories(scratch.dir);
  return scratch.dir;
}

Bytes ReadFile(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return Bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

void WriteFile(const fs::path& p, const Bytes& b, std::size_t n) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(n));
}

/// Deterministic payload of message k on channel c (length varies).
Bytes Payload(std::uint16_t c, std::uint32_t k) {
  Bytes b(4 + (k * 7 + c * 13) % 97);
  b[0] = 0;
  b[1] = 1;
  for (std::size_t i = 4; i < b.size(); ++i) b[i] = static_cast<std::uint8_t>(k * 31 + c + i);
  return b;
}

struct Written {
  std::vector<Message> messages;  // in write order
  std::uint16_t channels = 0;
};

/// Writes 3 channels x n messages; log times slightly out of order inside chunks.
Written WriteSample(const fs::path& path, Compression c, std::uint64_t chunk_size, std::uint32_t n) {
  McapWriterOptions o;
  o.compression = c;
  o.chunk_size = chunk_size;
  McapWriter w(path.string(), o);
  const std::string idl = "module m { struct A { double x; }; };";
  const std::uint16_t s1 = w.AddSchema("m::A", "omgidl", Bytes(idl.begin(), idl.end()));
  const std::uint16_t s2 = w.AddSchema("x::Unknown", "", {});
  REQUIRE(w.AddSchema("m::A", "omgidl", Bytes(idl.begin(), idl.end())) == s1);  // reused
  Written out;
  const std::uint16_t c0 = w.AddChannel("stork/a", "cdr", s1, {{"reliability", "reliable"}});
  const std::uint16_t c1 = w.AddChannel("stork/b", "cdr", s2, {});
  const std::uint16_t c2 = w.AddChannel("stork/c", "cdr", 0, {});
  out.channels = 3;
  const std::uint64_t t0 = 1'700'000'000'000'000'000ull;
  for (std::uint32_t k = 0; k < n; ++k) {
    for (std::uint16_t ch : {c0, c1, c2}) {
      Message m;
      m.channel_id = ch;
      m.sequence = k + 1;
      // Every 5th message is logged 300 us "early": tests log-time ordering of the indexed read.
      m.log_time = t0 + k * 1'000'000ull + ch * 1000ull - (k % 5 == 4 ? 300'000ull : 0ull);
      m.publish_time = m.log_time - 50'000;
      m.data = Payload(ch, k);
      w.Write(m);
      out.messages.push_back(m);
    }
  }
  w.AddMetadata(Metadata{"test.meta", {{"k", "v"}, {"n", std::to_string(n)}}});
  w.Close();
  return out;
}

bool SameMessage(const Message& a, const Message& b) {
  return a.channel_id == b.channel_id && a.sequence == b.sequence && a.log_time == b.log_time &&
         a.publish_time == b.publish_time && a.data == b.data;
}

}  // namespace

TEST_CASE("CRC-32 matches the IEEE check value", "[unit]") {
  const char* s = "123456789";
  CHECK(Crc32(s, 9) == 0xCBF43926u);
  std::uint32_t run = kCrc32Init;
  run = Crc32Update(run, s, 4);
  run = Crc32Update(run, s + 4, 5);
  CHECK(Crc32Final(run) == 0xCBF43926u);
}

TEST_CASE("MCAP write -> read round trip", "[unit]") {
  const Compression c = GENERATE(Compression::kZstd, Compression::kLz4, Compression::kNone);
  INFO("compression " << (c == Compression::kNone ? "none" : CompressionName(c)));
  const fs::path path = TempDir() / (std::string("roundtrip_") + CompressionName(c) + ".mcap");
  const std::uint32_t n = 500;
  const Written w = WriteSample(path, c, 8 * 1024, n);

  McapReader r(path.string());
  CHECK(r.header().library == "stork-bag");
  REQUIRE(r.ReadSummary());
  const Summary& s = r.summary();
  REQUIRE(s.schemas.size() == 2);
  CHECK(s.schemas.at(1).name == "m::A");
  CHECK(s.schemas.at(1).encoding == "omgidl");
  CHECK(s.schemas.at(2).encoding.empty());
  CHECK(s.schemas.at(2).data.empty());
  REQUIRE(s.channels.size() == 3);
  CHECK(s.channels.at(0).topic == "stork/a");
  CHECK(s.channels.at(0).message_encoding == "cdr");
  CHECK(s.channels.at(0).metadata.at("reliability") == "reliable");
  CHECK(s.channels.at(2).schema_id == 0);

  // Statistics agree with what was written.
  REQUIRE(s.statistics);
  const Statistics& st = *s.statistics;
  CHECK(st.message_count == w.messages.size());
  CHECK(st.channel_count == 3);
  CHECK(st.schema_count == 2);
  CHECK(st.metadata_count == 1);
  CHECK(st.chunk_count == s.chunk_indexes.size());
  CHECK(st.chunk_count > 5);
  for (std::uint16_t ch = 0; ch < 3; ++ch) CHECK(st.channel_message_counts.at(ch) == n);
  std::uint64_t tmin = UINT64_MAX, tmax = 0;
  for (const auto& m : w.messages) {
    tmin = std::min(tmin, m.log_time);
    tmax = std::max(tmax, m.log_time);
  }
  CHECK(st.message_start_time == tmin);
  CHECK(st.message_end_time == tmax);

  // Chunk indexes: compression, sizes, one message index per channel present.
  for (const auto& ci : s.chunk_indexes) {
    CHECK(ci.compression == CompressionName(c));
    CHECK(ci.message_index_offsets.size() == 3);
    CHECK(ci.message_index_length > 0);
    if (c == Compression::kNone) CHECK(ci.compressed_size == ci.uncompressed_size);
  }
  // Summary offsets name the groups present.
  std::vector<int> groups;
  for (const auto& so : s.summary_offsets) groups.push_back(so.group_opcode);
  CHECK(groups == std::vector<int>{0x03, 0x04, 0x0B, 0x08, 0x0D});

  // Metadata through its index.
  REQUIRE(s.metadata_indexes.size() == 1);
  const Metadata md = r.ReadMetadata(s.metadata_indexes[0]);
  CHECK(md.name == "test.meta");
  CHECK(md.metadata.at("n") == std::to_string(n));

  // Streaming read: every message in file order, data-section CRC checked at Data End.
  std::vector<Message> streamed;
  ScanVisitor v;
  v.message = [&](const Message& m) { streamed.push_back(m); };
  int chunks = 0, indexes = 0;
  v.chunk = [&](std::uint64_t, std::uint64_t, const ChunkHeader& h) {
    ++chunks;
    CHECK(h.uncompressed_crc != 0);
  };
  v.message_index = [&](const MessageIndex&) { ++indexes; };
  REQUIRE_NOTHROW(r.Scan(v));
  REQUIRE(streamed.size() == w.messages.size());
  for (std::size_t i = 0; i < streamed.size(); ++i) REQUIRE(SameMessage(streamed[i], w.messages[i]));
  CHECK(chunks == static_cast<int>(st.chunk_count));
  CHECK(indexes == 3 * chunks);

  // Indexed read through message indexes: log-time order, same multiset of messages.
  std::vector<Message> indexed;
  r.ReadMessages([&](const Message& m) { indexed.push_back(m); });
  REQUIRE(indexed.size() == w.messages.size());
  CHECK(std::is_sorted(indexed.begin(), indexed.end(),
                       [](const Message& a, const Message& b) { return a.log_time < b.log_time; }));
  auto key = [](const Message& m) { return std::make_pair(m.log_time, m.channel_id); };
  std::vector<Message> expect = w.messages;
  std::stable_sort(expect.begin(), expect.end(),
                   [&](const Message& a, const Message& b) { return key(a) < key(b); });
  for (std::size_t i = 0; i < indexed.size(); ++i) REQUIRE(SameMessage(indexed[i], expect[i]));

  // Filters: one channel, a time window.
  ReadOptions one;
  one.channel_ids = std::set<std::uint16_t>{1};
  one.start_time = tmin + 100'000'000ull;
  one.end_time = tmin + 199'999'999ull;
  std::size_t count = 0;
  r.ReadMessages(
      [&](const Message& m) {
        ++count;
        CHECK(m.channel_id == 1);
        CHECK(m.log_time >= one.start_time);
        CHECK(m.log_time <= one.end_time);
      },
      one);
  CHECK(count >= 99);
  CHECK(count <= 101);
}

TEST_CASE("MCAP reader detects a damaged chunk and a damaged summary", "[unit]") {
  const fs::path path = TempDir() / "damaged.mcap";
  WriteSample(path, Compression::kNone, 4096, 100);
  const Bytes good = ReadFile(path);
  McapReader probe(good);
  REQUIRE(probe.ReadSummary());
  const ChunkIndex ci = probe.summary().chunk_indexes.at(1);

  Bytes bad = good;
  bad[ci.chunk_start_offset + ci.chunk_length - 10] ^= 0x40;  // inside the records
  McapReader r(bad);
  REQUIRE(r.ReadSummary());
  CHECK_THROWS_WITH(r.ReadMessages([](const Message&) {}), Catch::Contains("CRC"));
  CHECK_THROWS_AS(r.Scan({}), McapError);

  Bytes bad_summary = good;
  bad_summary[probe.footer().summary_start + 20] ^= 0x01;
  McapReader r2(bad_summary);
  CHECK_THROWS_WITH(r2.ReadSummary(), Catch::Contains("summary CRC"));

  CHECK_THROWS_AS(McapReader(Bytes{1, 2, 3}), McapError);
  CHECK_THROWS_AS(McapReader((TempDir() / "does_not_exist.mcap").string()), McapError);
}

TEST_CASE("truncated files never crash the reader and recover salvages every complete chunk",
          "[unit]") {
  const Compression c = GENERATE(Compression::kZstd, Compression::kLz4, Compression::kNone);
  const fs::path dir = TempDir();
  const fs::path path = dir / (std::string("full_") + CompressionName(c) + ".mcap");
  const Written w = WriteSample(path, c, 2048, 300);
  const Bytes full = ReadFile(path);

  // Complete chunks by end offset, and how many messages each holds.
  McapReader probe(full);
  REQUIRE(probe.ReadSummary());
  std::vector<std::pair<std::uint64_t, std::uint64_t>> chunk_end_messages;
  for (const auto& ci : probe.summary().chunk_indexes) {
    std::uint64_t k = 0;
    ForEachRecord(probe.ReadChunkRecords(ci.chunk_start_offset, ci.chunk_length),
                  [&](Opcode op, const std::uint8_t*, std::size_t, std::uint64_t) {
                    if (op == Opcode::kMessage) ++k;
                  });
    chunk_end_messages.emplace_back(ci.chunk_start_offset + ci.chunk_length, k);
  }
  const std::uint64_t data_end = probe.footer().summary_start;

  std::mt19937 rng(20240605u + static_cast<unsigned>(c));
  std::uniform_int_distribution<std::size_t> cut_at(0, full.size() - 1);
  const fs::path cut_path = dir / "cut.mcap";
  const fs::path out_path = dir / "cut.recovered.mcap";
  for (int trial = 0; trial < 60; ++trial) {
    const std::size_t cut = trial == 0 ? data_end - 3 : cut_at(rng);
    INFO("cut at " << cut << " of " << full.size());
    std::uint64_t expect = 0;
    for (const auto& [end, k] : chunk_end_messages) expect += end <= cut ? k : 0;

    // In-memory reader: only McapError, never a crash or another exception type.
    try {
      McapReader r(Bytes(full.begin(), full.begin() + static_cast<std::ptrdiff_t>(cut)));
      CHECK_THROWS_AS(r.ReadSummary(), McapError);
      std::uint64_t seen = 0;
      ScanVisitor v;
      v.message = [&](const Message&) { ++seen; };
      if (cut < data_end) {
        CHECK_THROWS_AS(r.Scan(v), McapError);
        CHECK(seen == expect);
      } else {  // only the summary is cut: the data section is whole
        CHECK_NOTHROW(r.Scan(v));
        CHECK(seen == w.messages.size());
      }
    } catch (const McapError&) {
      CHECK(cut < 8 + 64);  // only a cut inside magic/header fails at open
      continue;
    }

    WriteFile(cut_path, full, cut);
    const RecoverResult rr = RecoverMcap(cut_path.string(), out_path.string());
    CHECK(rr.complete == (cut >= data_end));
    CHECK(rr.messages == (cut < data_end ? expect : w.messages.size()));
    McapReader rec(out_path.string());
    REQUIRE(rec.ReadSummary());
    CHECK(rec.summary().channels.size() == 3);
    REQUIRE(rec.summary().statistics);
    CHECK(rec.summary().statistics->message_count == rr.messages);
    std::vector<Message> got;
    REQUIRE_NOTHROW(rec.Scan(ScanVisitor{nullptr, nullptr,
                                         [&](const Message& m) { got.push_back(m); }, nullptr,
                                         nullptr, nullptr, nullptr}));
    REQUIRE(got.size() == rr.messages);
    for (std::size_t i = 0; i < got.size(); ++i) REQUIRE(SameMessage(got[i], w.messages[i]));
  }
}

TEST_CASE("random byte damage gives McapError and never a crash", "[unit]") {
  const fs::path path = TempDir() / "fuzz_base.mcap";
  WriteSample(path, Compression::kZstd, 2048, 80);
  const Bytes full = ReadFile(path);
  std::mt19937 rng(777u);
  std::uniform_int_distribution<std::size_t> pos(0, full.size() - 1);
  std::uniform_int_distribution<int> byte(0, 255);
  int errors = 0;
  for (int trial = 0; trial < 300; ++trial) {
    Bytes b = full;
    const int flips = 1 + trial % 4;
    for (int k = 0; k < flips; ++k) b[pos(rng)] = static_cast<std::uint8_t>(byte(rng));
    try {
      McapReader r(std::move(b));
      if (r.ReadSummary()) r.ReadMessages([](const Message&) {});
      r.Scan({});
    } catch (const McapError&) {
      ++errors;
    }
  }
  CHECK(errors > 200);  // almost every damage is detected (CRCs everywhere)
}

TEST_CASE("a closed file recovers to the same messages", "[unit]") {
  const fs::path dir = TempDir();
  const Written w = WriteSample(dir / "closed.mcap", Compression::kLz4, 4096, 50);
  const RecoverResult rr = RecoverMcap((dir / "closed.mcap").string(), (dir / "closed2.mcap").string());
  CHECK(rr.complete);
  CHECK(rr.messages == w.messages.size());
  CHECK(rr.metadata == 1);
  CHECK_THROWS_AS(RecoverMcap((dir / "closed.mcap").string(), (dir / "closed.mcap").string()),
                  McapError);
}

TEST_CASE("an unwritable path is a clear error", "[unit]") {
  CHECK_THROWS_WITH(McapWriter("/nonexistent-dir/x.mcap"), Catch::Contains("cannot create"));
}

// ---- IDL and CDR --------------------------------------------------------------------------------

TEST_CASE("self-contained IDL of Stork's types", "[unit]") {
  const IdlCatalog& cat = IdlCatalog::Embedded();
  const std::string sd = cat.SelfContained("stork::msg::SensorData");
  REQUIRE_FALSE(sd.empty());
  CHECK(sd.find("#include") == std::string::npos);
  CHECK(sd.find("struct MsgHeader") < sd.find("struct SensorData"));
  const std::string dr = cat.SelfContained("stork::msg::DisturbanceReport");
  CHECK(dr.find("enum FailureReason") != std::string::npos);  // from ground_truth.idl
  CHECK(dr.find("struct MsgHeader") != std::string::npos);    // from common.idl, once
  CHECK(dr.find("struct MsgHeader") == dr.rfind("struct MsgHeader"));
  CHECK(cat.SelfContained("other::Type").empty());

  for (const char* t : {"stork::msg::SensorData", "stork::msg::GroundTruth", "stork::msg::JointCommand",
                        "stork::msg::RobotState", "stork::msg::SwingPlan", "stork::msg::WbcDiagnostics",
                        "stork::msg::Disturbance", "stork::msg::DisturbanceReport"}) {
    INFO(t);
    IdlRegistry reg;
    REQUIRE_NOTHROW(reg.Parse(cat.SelfContained(t)));
    REQUIRE_NOTHROW(reg.Columns(t));
  }
}

TEST_CASE("CDR walker decodes what the generated type serialized", "[unit]") {
  stork::msg::SensorData msg;
  msg.header().tick(12345);
  msg.header().stamp_ns(-7);
  msg.header().sent_ns(99);
  for (int i = 0; i < 10; ++i) {
    msg.joint_position()[i] = 0.5 * i;
    msg.joint_velocity()[i] = -1.0 * i;
    msg.joint_torque()[i] = 100.0 + i;
  }
  msg.imu().orientation().w(0.25);
  msg.imu().linear_acceleration().z(-9.81);
  msg.foot_wrench()[1].torque().z(3.5);
  stork::msg::SensorDataPubSubType type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.m_typeSize);
  REQUIRE(type.serialize(&msg, &payload));

  IdlRegistry reg;
  reg.Parse(IdlCatalog::Embedded().SelfContained("stork::msg::SensorData"));
  const auto cols = reg.Columns("stork::msg::SensorData");
  const auto vals = reg.Decode("stork::msg::SensorData", payload.data, payload.length);
  REQUIRE(cols.size() == 3 + 30 + 10 + 12);
  REQUIRE(vals.size() == cols.size());
  auto value = [&](const std::string& c) {
    const auto it = std::find(cols.begin(), cols.end(), c);
    REQUIRE(it != cols.end());
    return vals[static_cast<std::size_t>(it - cols.begin())];
  };
  CHECK(value("header.tick") == "12345");
  CHECK(value("header.stamp_ns") == "-7");
  CHECK(value("joint_position[3]") == "1.5");
  CHECK(value("joint_torque[9]") == "109");
  CHECK(value("imu.orientation.w") == "0.25");
  CHECK(value("imu.linear_acceleration.z") == "-9.8100000000000005");
  CHECK(value("foot_wrench[1].torque.z") == "3.5");
  CHECK_THROWS_AS(reg.Decode("stork::msg::SensorData", payload.data, payload.length - 9), IdlError);
}

TEST_CASE("IDL parser: enums strings sequences typedefs and errors", "[unit]") {
  IdlRegistry reg;
  reg.Parse(R"(
    // comment
    module a { module b {
      enum Color { RED, GREEN, BLUE };
      typedef double Pair[2];
      struct Inner { @key unsigned short id; };
      struct S { Color c; string<8> name; sequence<long> xs; Pair p; Inner in[2]; boolean f; };
    }; };)");
  CHECK(reg.Columns("a::b::S") == std::vector<std::string>{"c", "name", "xs", "p[0]", "p[1]",
                                                            "in[0].id", "in[1].id", "f"});
  // CDR LE: enum 2 (BLUE), string "hi", sequence {7, -1}, doubles 1.5 2.5, ids 3 4, true.
  const Bytes cdr = {0, 1, 0, 0,  2, 0, 0, 0,  3, 0, 0, 0, 'h', 'i', 0, 0,  2, 0, 0, 0,  7, 0, 0, 0,
                     0xff, 0xff, 0xff, 0xff,  0, 0, 0, 0, 0, 0, 0xf8, 0x3f,  0, 0, 0, 0, 0, 0, 4, 0x40,
                     3, 0, 4, 0,  1};
  const auto v = reg.Decode("a::b::S", cdr.data(), cdr.size());
  CHECK(v == std::vector<std::string>{"BLUE", "hi", "7;-1", "1.5", "2.5", "3", "4", "1"});
  CHECK_THROWS_AS(IdlRegistry().Parse("struct X { double }"), IdlError);
  CHECK_THROWS_AS(IdlRegistry().Parse("union U switch (long) { case 1: long a; };"), IdlError);
}
