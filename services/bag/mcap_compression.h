#pragma once
// Chunk compression for MCAP: zstd (a zstd frame) and lz4 (an LZ4 *frame*, as the spec's lz4 means).

#include <cstddef>
#include <cstdint>

#include "mcap_types.h"

namespace stork::bag {

/// Largest uncompressed chunk the reader accepts (a damaged size field must not allocate GiBs).
inline constexpr std::uint64_t kMaxChunkUncompressedSize = 512ull << 20;

/// Compresses `size` bytes with `c` (kNone copies); zstd at `zstd_level` (1..19).
Bytes Compress(Compression c, const std::uint8_t* data, std::size_t size, int zstd_level = 3);

/// Decompresses a chunk's records. `compression` is the chunk's field ("zstd", "lz4", ""). The
/// output must be exactly `uncompressed_size` bytes. Throws McapError on an unknown algorithm,
/// corrupt data or a size mismatch.
Bytes Decompress(const std::string& compression, const std::uint8_t* data, std::size_t size,
                 std::uint64_t uncompressed_size);

}  // namespace stork::bag
