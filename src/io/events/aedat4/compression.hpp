#pragma once
// Packet body (de)compression for AEDAT4: one LZ4 or ZSTD frame per body, or raw bytes.

#include <algorithm>
#include <cstddef>
#include <stdexcept>
#include <string_view>
#include <vector>

#include "evalt/io/events/aedat4.hpp"
#include "io/byte_buffer.hpp"

struct LZ4F_dctx_s;
struct ZSTD_DCtx_s;
struct ZSTD_CCtx_s;

namespace evalt::aedat4 {

/// Thrown for a body that does not decompress; the caller adds the file and offset.
struct CodecError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// Reusable decompression contexts and output buffer.
class Decompressor {
public:
  Decompressor();
  ~Decompressor();
  Decompressor(const Decompressor&) = delete;
  Decompressor& operator=(const Decompressor&) = delete;

  /// Decompresses one body; the result is valid until the next call. Refuses output beyond
  /// `max_bytes`. The output buffer only ever grows, and is never cleared or zero-filled again.
  std::string_view run(Aedat4Compression c, std::string_view body, std::size_t max_bytes);
  /// Gives the output buffer back when it holds more than `bytes` (a kept decoder keeps
  /// what the usual packets need, not what the largest one took).
  void release_beyond(std::size_t bytes) noexcept {
    if (buffer_.capacity() > bytes) io_detail::ByteBuffer().swap(buffer_);
  }

private:
  // At least `at_least` bytes, of which the first `keep` are carried over.
  void grow(std::size_t at_least, std::size_t keep, std::size_t max_bytes);
  // The buffer's bytes that a body limited to `max_bytes` may fill (it may be larger from an
  // earlier body).
  std::size_t usable(std::size_t max_bytes) const noexcept { return std::min(buffer_.size(), max_bytes); }
  io_detail::ByteBuffer buffer_;
  LZ4F_dctx_s* lz4_ = nullptr;
  bool lz4_dirty_ = false;  // a frame was left unfinished: the context is replaced
  ZSTD_DCtx_s* zstd_ = nullptr;
};

/// A reusable compression context. With `checksums`, frames carry a checksum of their content
/// (LZ4's content checksum, ZSTD's checksum flag): the format has none of its own, and a
/// decoder verifies it whenever it is present.
class Compressor {
public:
  explicit Compressor(bool checksums);
  ~Compressor();
  Compressor(const Compressor&) = delete;
  Compressor& operator=(const Compressor&) = delete;

  /// Compresses `in` as one frame into `out` (capacity kept).
  void run(Aedat4Compression c, std::string_view in, std::vector<char>& out);

private:
  ZSTD_CCtx_s* zstd_ = nullptr;
  bool checksums_;
};

}  // namespace evalt::aedat4
