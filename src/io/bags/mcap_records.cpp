#include "io/bags/mcap_records.hpp"

#include <array>
#include <memory>

#include <lz4frame.h>
#include <zstd.h>

namespace evalt::mcap_detail {
namespace {

// zlib is not among evalt's dependencies, and the tables are 8 KiB, built at compile time.
// Slicing by 8 (table k advances a byte's CRC by k more zero bytes) takes 8 bytes a step: a
// byte at a time, the check would cost more than reading an uncompressed chunk.
using CrcTables = std::array<std::array<std::uint32_t, 256>, 8>;
constexpr CrcTables make_crc_tables() {
  CrcTables t{};
  for (std::uint32_t n = 0; n < 256; ++n) {
    std::uint32_t c = n;
    for (int k = 0; k < 8; ++k) c = (c & 1u) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
    t[0][n] = c;
  }
  for (std::size_t k = 1; k < 8; ++k) {
    for (std::size_t n = 0; n < 256; ++n) t[k][n] = (t[k - 1][n] >> 8) ^ t[0][t[k - 1][n] & 0xFFu];
  }
  return t;
}
constexpr CrcTables crc_tables = make_crc_tables();

struct Lz4Context {
  LZ4F_dctx* dctx = nullptr;
  Lz4Context() {
    if (LZ4F_isError(LZ4F_createDecompressionContext(&dctx, LZ4F_VERSION))) dctx = nullptr;
  }
  ~Lz4Context() {
    if (dctx != nullptr) LZ4F_freeDecompressionContext(dctx);
  }
  Lz4Context(const Lz4Context&) = delete;
  Lz4Context& operator=(const Lz4Context&) = delete;
};

std::string inflate_lz4(std::span<const std::uint8_t> in, std::span<std::uint8_t> out) {
  // One context per thread, reset for each chunk: a chunk is one LZ4 frame.
  thread_local Lz4Context context;
  if (context.dctx == nullptr) return "lz4: cannot create a decompression context";
  LZ4F_resetDecompressionContext(context.dctx);
  std::size_t in_at = 0, out_at = 0;
  while (true) {
    std::size_t in_size = in.size() - in_at, out_size = out.size() - out_at;
    const std::size_t hint =
        LZ4F_decompress(context.dctx, out.data() + out_at, &out_size, in.data() + in_at, &in_size, nullptr);
    if (LZ4F_isError(hint)) return std::string("lz4: ") + LZ4F_getErrorName(hint);
    in_at += in_size;
    out_at += out_size;
    if (hint == 0) break;  // the frame is complete
    if (in_size == 0 && out_size == 0) {
      return out_at == out.size() ? "lz4: the frame holds more than the chunk's uncompressed size"
                                  : "lz4: the frame ends early";
    }
  }
  if (out_at != out.size()) {
    return "lz4: " + std::to_string(out_at) + " bytes, the chunk declares " + std::to_string(out.size());
  }
  return {};
}

std::string inflate_zstd(std::span<const std::uint8_t> in, std::span<std::uint8_t> out) {
  thread_local std::unique_ptr<ZSTD_DCtx, decltype(&ZSTD_freeDCtx)> dctx(ZSTD_createDCtx(), &ZSTD_freeDCtx);
  if (!dctx) return "zstd: cannot create a decompression context";
  const std::size_t n = ZSTD_decompressDCtx(dctx.get(), out.data(), out.size(), in.data(), in.size());
  if (ZSTD_isError(n)) return std::string("zstd: ") + ZSTD_getErrorName(n);
  if (n != out.size()) {
    return "zstd: " + std::to_string(n) + " bytes, the chunk declares " + std::to_string(out.size());
  }
  return {};
}

}  // namespace

std::uint32_t crc32(std::span<const std::uint8_t> bytes, std::uint32_t crc) noexcept {
  const auto& t = crc_tables;
  crc = ~crc;
  std::size_t i = 0;
  for (; i + 8 <= bytes.size(); i += 8) {
    const std::uint32_t lo = crc ^ load_u32(bytes.data() + i), hi = load_u32(bytes.data() + i + 4);
    crc = t[7][lo & 0xFFu] ^ t[6][(lo >> 8) & 0xFFu] ^ t[5][(lo >> 16) & 0xFFu] ^ t[4][lo >> 24] ^ t[3][hi & 0xFFu] ^
          t[2][(hi >> 8) & 0xFFu] ^ t[1][(hi >> 16) & 0xFFu] ^ t[0][hi >> 24];
  }
  for (; i < bytes.size(); ++i) crc = t[0][(crc ^ bytes[i]) & 0xFFu] ^ (crc >> 8);
  return ~crc;
}

std::string decompress_chunk(std::string_view compression, std::span<const std::uint8_t> in,
                             std::span<std::uint8_t> out) {
  if (compression == "zstd") return inflate_zstd(in, out);
  if (compression == "lz4") return inflate_lz4(in, out);
  return "unknown chunk compression '" + std::string(compression) + "'";
}

}  // namespace evalt::mcap_detail
