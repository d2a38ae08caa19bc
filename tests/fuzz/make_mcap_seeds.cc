// Writes the small MCAP seeds of tests/fuzz/corpus/mcap/ with Stork's own MCAP writer:
//   make_mcap_seeds OUTDIR
// Complete files with each chunk compression, several chunks, metadata, a file without messages,
// and truncated copies (what a killed recorder leaves). Each is well under 2 KB.

#include <cstdint>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <string>

#include "mcap_types.h"
#include "mcap_writer.h"

namespace {

using stork::bag::Bytes;
using stork::bag::Compression;

void WriteBag(const std::string& path, Compression compression, int messages) {
  stork::bag::McapWriterOptions o;
  o.compression = compression;
  o.chunk_size = 96;  // a few messages per chunk: several chunks and message indexes
  o.profile = "ros2";
  stork::bag::McapWriter w(path, o);
  const std::string idl = "module m { struct A { uint64 tick; double x[3]; }; };";
  const std::uint16_t s = w.AddSchema("m::A", "omgidl", Bytes(idl.begin(), idl.end()));
  const std::uint16_t a = w.AddChannel("stork/a", "cdr", s, {{"reliability", "reliable"}});
  const std::uint16_t b = w.AddChannel("stork/b", "cdr", 0, {});
  for (int i = 0; i < messages; ++i) {
    Bytes payload = {0, 1, 0, 0, static_cast<std::uint8_t>(i), 0, 0, 0, 0, 0, 0, 0};
    payload.resize(4 + 8 + 24, static_cast<std::uint8_t>(i * 7));
    w.Write(i % 3 == 2 ? b : a, static_cast<std::uint32_t>(i), 1'000'000ULL * (i + 1),
            1'000'000ULL * (i + 1) - 500, payload.data(), payload.size());
  }
  w.AddMetadata({"stork_drops", {{"stork/a", "3/3, lost 0"}}});
  w.Close();
}

Bytes Read(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return Bytes(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

void WritePrefix(const std::string& path, const Bytes& bytes, std::size_t n) {
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(n));
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: make_mcap_seeds OUTDIR\n");
    return 2;
  }
  const std::string dir = argv[1];
  WriteBag(dir + "/zstd.mcap", Compression::kZstd, 6);
  WriteBag(dir + "/lz4.mcap", Compression::kLz4, 6);
  WriteBag(dir + "/none.mcap", Compression::kNone, 6);
  WriteBag(dir + "/empty.mcap", Compression::kZstd, 0);
  const Bytes full = Read(dir + "/none.mcap");
  WritePrefix(dir + "/truncated_half.mcap", full, full.size() / 2);       // mid-chunk: a kill
  WritePrefix(dir + "/truncated_footer.mcap", full, full.size() - 12);    // footer cut
  WritePrefix(dir + "/magic_only.mcap", full, 8);
  return 0;
}
