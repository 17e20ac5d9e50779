#include "io/bags/chunk_decompression.hpp"

#include <climits>
#include <new>

#include <bzlib.h>
#include <lz4frame.h>

namespace evalt::ros1 {

ChunkDecompressor::ChunkDecompressor() {
  LZ4F_dctx* ctx = nullptr;
  if (LZ4F_isError(LZ4F_createDecompressionContext(&ctx, LZ4F_VERSION))) throw std::bad_alloc();
  lz4_ = ctx;
}

ChunkDecompressor::~ChunkDecompressor() { LZ4F_freeDecompressionContext(static_cast<LZ4F_dctx*>(lz4_)); }

std::string ChunkDecompressor::decompress(const std::string& compression, std::span<const std::uint8_t> compressed,
                                          std::size_t size, std::vector<std::uint8_t>& out) {
  out.resize(size);
  if (compression == "bz2") {
    if (compressed.size() > UINT_MAX || size > UINT_MAX) return "bz2 chunk too large";
    // One byte of room past the declared size tells a chunk that decompresses to more.
    out.resize(size + 1);
    unsigned int produced = static_cast<unsigned int>(size + 1);
    const int rc = BZ2_bzBuffToBuffDecompress(reinterpret_cast<char*>(out.data()), &produced,
                                              const_cast<char*>(reinterpret_cast<const char*>(compressed.data())),
                                              static_cast<unsigned int>(compressed.size()), 0, 0);
    out.resize(size);
    if (rc == BZ_OUTBUFF_FULL)
      return "bz2 chunk decompresses to more than its declared " + std::to_string(size) + " bytes";
    if (rc != BZ_OK) return "bz2 chunk does not decompress (libbz2 error " + std::to_string(rc) + ")";
    if (produced != size)
      return "bz2 chunk decompresses to " + std::to_string(produced) + " bytes, not its declared " +
             std::to_string(size);
    return {};
  }
  if (compression == "lz4") {
    auto* ctx = static_cast<LZ4F_dctx*>(lz4_);
    LZ4F_resetDecompressionContext(ctx);
    std::size_t in_pos = 0, out_pos = 0;
    std::size_t hint = 1;
    while (hint != 0) {
      std::size_t src = compressed.size() - in_pos, dst = size - out_pos;
      if (src == 0) return "lz4 chunk ends inside its frame";
      hint = LZ4F_decompress(ctx, out.data() + out_pos, &dst, compressed.data() + in_pos, &src, nullptr);
      if (LZ4F_isError(hint)) return std::string("lz4 chunk does not decompress: ") + LZ4F_getErrorName(hint);
      in_pos += src;
      out_pos += dst;
      // A frame that needs more room than the declared size is damage, not a reason to grow.
      if (hint != 0 && src == 0 && dst == 0)
        return "lz4 chunk decompresses to more than its declared " + std::to_string(size) + " bytes";
    }
    if (out_pos != size)
      return "lz4 chunk decompresses to " + std::to_string(out_pos) + " bytes, not its declared " +
             std::to_string(size);
    if (in_pos != compressed.size())
      return "lz4 chunk has " + std::to_string(compressed.size() - in_pos) + " bytes after its frame";
    return {};
  }
  return "chunk compression '" + compression + "' is not one of none, bz2, lz4";
}

}  // namespace evalt::ros1
