// libFuzzer target: bytes -> every entry point of the MCAP library (services/bag, stork_mcap):
// the streaming read (Scan), the indexed read (ReadSummary, ReadMessages, ReadMetadata,
// ReadChunkRecords), from memory and from a file, and RecoverMcap into a temporary file.
// Contract: a result or a McapError; any other exception, a crash, a hang, a leak or a sanitizer
// report is a finding. A recovered file must itself read back completely, with the message count
// RecoverMcap reported.

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <set>
#include <string>

#include "mcap_reader.h"
#include "mcap_recover.h"
#include "mcap_types.h"

namespace {

using stork::bag::Bytes;
using stork::bag::McapError;
using stork::bag::McapReader;

[[noreturn]] void Violation(const char* who, const char* what) {
  std::fprintf(stderr, "fuzz_mcap: %s: %s\n", who, what);
  std::abort();
}

/// Runs `fn`; McapError is the expected failure, any other exception a contract violation.
bool Expect(const char* who, const std::function<void()>& fn) {
  try {
    fn();
    return true;
  } catch (const McapError&) {
    return false;
  } catch (const std::exception& e) {
    Violation(who, (std::string("threw something other than McapError: ") + e.what()).c_str());
  } catch (...) {
    Violation(who, "threw a non-std exception");
  }
}

std::string TempPath(const char* tag) {
  char tmpl[64];
  std::snprintf(tmpl, sizeof tmpl, "/tmp/stork_fuzz_mcap_%s_XXXXXX", tag);
  const int fd = mkstemp(tmpl);
  if (fd < 0) std::abort();
  close(fd);
  return tmpl;
}

struct TempFiles {
  std::string in = TempPath("in");
  std::string out = TempPath("out");
  ~TempFiles() {
    std::remove(in.c_str());
    std::remove(out.c_str());
  }
};
TempFiles* g_files = nullptr;

void WriteFile(const std::string& path, const std::uint8_t* data, std::size_t size) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) std::abort();
  if (size > 0 && std::fwrite(data, 1, size, f) != size) std::abort();
  std::fclose(f);
}

std::uint64_t ScanAll(McapReader& reader) {
  std::uint64_t messages = 0;
  stork::bag::ScanVisitor v;
  v.schema = [](const stork::bag::Schema&) {};
  v.channel = [](const stork::bag::Channel&) {};
  v.message = [&](const stork::bag::Message&) { ++messages; };
  v.chunk = [](std::uint64_t, std::uint64_t, const stork::bag::ChunkHeader&) {};
  v.chunk_end = [](std::uint64_t) {};
  v.message_index = [](const stork::bag::MessageIndex&) {};
  v.metadata = [](const stork::bag::Metadata&, std::uint64_t, std::uint64_t) {};
  std::uint64_t stop = 0;
  reader.Scan(v, &stop);
  if (stop > reader.size()) Violation("Scan", "stop offset past the end of the file");
  return messages;
}

/// The indexed read and everything the summary points to. Returns the message count.
std::uint64_t ReadIndexed(McapReader& reader) {
  std::uint64_t messages = 0;
  if (!reader.ReadSummary()) return 0;
  const stork::bag::Summary& s = reader.summary();
  reader.ReadMessages([&](const stork::bag::Message&) { ++messages; });
  for (const auto& mi : s.metadata_indexes) (void)reader.ReadMetadata(mi);
  for (const auto& ci : s.chunk_indexes) {
    stork::bag::ChunkHeader h;
    (void)reader.ReadChunkRecords(ci.chunk_start_offset, ci.chunk_length, &h);
  }
  return messages;
}

void ReadFiltered(McapReader& reader) {
  if (!reader.ReadSummary()) return;
  stork::bag::ReadOptions o;
  o.start_time = 1;
  o.end_time = 1'000'000'000ULL;
  o.channel_ids = std::set<std::uint16_t>{1};
  reader.ReadMessages([](const stork::bag::Message&) {}, o);
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  static TempFiles files;
  g_files = &files;
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const Bytes bytes(data, data + size);
  // From memory.
  Expect("Scan (memory)", [&] {
    McapReader r(bytes);
    ScanAll(r);
  });
  Expect("indexed read (memory)", [&] {
    McapReader r(bytes);
    ReadIndexed(r);
  });
  Expect("filtered indexed read (memory)", [&] {
    McapReader r(bytes);
    ReadFiltered(r);
  });
  // From a file (the pread path).
  WriteFile(g_files->in, data, size);
  Expect("Scan + indexed read (file)", [&] {
    McapReader r(g_files->in);
    ReadIndexed(r);
    McapReader r2(g_files->in);
    ScanAll(r2);
  });
  // Recovery: a success must leave a complete, readable file.
  stork::bag::RecoverResult rec;
  const bool recovered =
      Expect("RecoverMcap", [&] { rec = stork::bag::RecoverMcap(g_files->in, g_files->out); });
  if (recovered) {
    try {
      McapReader r(g_files->out);
      if (!r.ReadSummary()) Violation("RecoverMcap output", "has no summary section");
      const std::uint64_t indexed = ReadIndexed(r);
      McapReader r2(g_files->out);
      const std::uint64_t scanned = ScanAll(r2);
      if (indexed != rec.messages || scanned != rec.messages) {
        Violation("RecoverMcap output", "message count differs from RecoverResult::messages");
      }
    } catch (const std::exception& e) {
      Violation("RecoverMcap output does not read back", e.what());
    }
  }
  return 0;
}
