#include "mcap_compression.h"

#include <lz4frame.h>
#include <zstd.h>

#include <memory>
#include <string>

namespace stork::bag {
namespace {

Bytes CompressZstd(const std::uint8_t* data, std::size_t size, int level) {
  Bytes out(ZSTD_compressBound(size));
  const std::size_t n = ZSTD_compress(out.data(), out.size(), data, size, level);
  if (ZSTD_isError(n) != 0) throw McapError(std::string("zstd: ") + ZSTD_getErrorName(n));
  out.resize(n);
  return out;
}

Bytes CompressLz4(const std::uint8_t* data, std::size_t size) {
  LZ4F_preferences_t prefs{};
  prefs.frameInfo.contentSize = size;  // lets readers check the size before decoding
  prefs.frameInfo.blockSizeID = LZ4F_max4MB;
  Bytes out(LZ4F_compressFrameBound(size, &prefs));
  const std::size_t n = LZ4F_compressFrame(out.data(), out.size(), data, size, &prefs);
  if (LZ4F_isError(n) != 0) throw McapError(std::string("lz4: ") + LZ4F_getErrorName(n));
  out.resize(n);
  return out;
}

Bytes DecompressZstd(const std::uint8_t* data, std::size_t size, std::uint64_t expected) {
  const unsigned long long declared = ZSTD_getFrameContentSize(data, size);
  if (declared == ZSTD_CONTENTSIZE_ERROR) throw McapError("zstd chunk: not a zstd frame");
  if (declared != ZSTD_CONTENTSIZE_UNKNOWN && declared != expected) {
    throw McapError("zstd chunk: frame holds " + std::to_string(declared) +
                    " bytes, chunk header says " + std::to_string(expected));
  }
  Bytes out(expected);
  const std::size_t n = ZSTD_decompress(out.data(), out.size(), data, size);
  if (ZSTD_isError(n) != 0) throw McapError(std::string("zstd chunk: ") + ZSTD_getErrorName(n));
  if (n != expected) {
    throw McapError("zstd chunk: decompressed to " + std::to_string(n) + " bytes, expected " +
                    std::to_string(expected));
  }
  return out;
}

struct Lz4Context {
  LZ4F_dctx* ctx = nullptr;
  Lz4Context() {
    if (LZ4F_isError(LZ4F_createDecompressionContext(&ctx, LZ4F_VERSION)) != 0) ctx = nullptr;
  }
  ~Lz4Context() {
    if (ctx != nullptr) LZ4F_freeDecompressionContext(ctx);
  }
  Lz4Context(const Lz4Context&) = delete;
  Lz4Context& operator=(const Lz4Context&) = delete;
};

Bytes DecompressLz4(const std::uint8_t* data, std::size_t size, std::uint64_t expected) {
  Lz4Context dctx;
  if (dctx.ctx == nullptr) throw McapError("lz4: cannot create a decompression context");
  Bytes out(expected);
  std::size_t in_pos = 0;
  std::size_t out_pos = 0;
  bool frame_done = false;
  while (in_pos < size) {
    std::size_t in_n = size - in_pos;
    std::size_t out_n = out.size() - out_pos;
    const std::size_t hint = LZ4F_decompress(dctx.ctx, out.data() + out_pos, &out_n,
                                             data + in_pos, &in_n, nullptr);
    if (LZ4F_isError(hint) != 0) throw McapError(std::string("lz4 chunk: ") + LZ4F_getErrorName(hint));
    in_pos += in_n;
    out_pos += out_n;
    frame_done = hint == 0;
    if (in_n == 0 && out_n == 0) {
      throw McapError("lz4 chunk: decompresses to more than the " + std::to_string(expected) +
                      " bytes the chunk header says");
    }
  }
  if (!frame_done) throw McapError("lz4 chunk: frame is truncated");
  if (out_pos != expected) {
    throw McapError("lz4 chunk: decompressed to " + std::to_string(out_pos) + " bytes, expected " +
                    std::to_string(expected));
  }
  return out;
}

}  // namespace

Bytes Compress(Compression c, const std::uint8_t* data, std::size_t size, int zstd_level) {
  switch (c) {
    case Compression::kZstd:
      return CompressZstd(data, size, zstd_level);
    case Compression::kLz4:
      return CompressLz4(data, size);
    case Compression::kNone:
      break;
  }
  return Bytes(data, data + size);
}

Bytes Decompress(const std::string& compression, const std::uint8_t* data, std::size_t size,
                 std::uint64_t uncompressed_size) {
  if (uncompressed_size > kMaxChunkUncompressedSize) {
    throw McapError("chunk: uncompressed size " + std::to_string(uncompressed_size) +
                    " exceeds the reader's limit of " + std::to_string(kMaxChunkUncompressedSize));
  }
  if (compression.empty()) {
    if (size != uncompressed_size) {
      throw McapError("uncompressed chunk: " + std::to_string(size) + " record bytes, header says " +
                      std::to_string(uncompressed_size));
    }
    return Bytes(data, data + size);
  }
  if (compression == "zstd") return DecompressZstd(data, size, uncompressed_size);
  if (compression == "lz4") return DecompressLz4(data, size, uncompressed_size);
  throw McapError("chunk: unsupported compression '" + compression + "'");
}

}  // namespace stork::bag
