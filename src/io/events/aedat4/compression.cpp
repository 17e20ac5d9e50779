#include "compression.hpp"

#include <algorithm>
#include <cstring>
#include <string>

#include <lz4frame.h>
#include <lz4hc.h>
#include <zstd.h>

namespace evalt::aedat4 {

namespace {

/// The output a body of `body_bytes` of unknown decompressed size starts with: grown as it fills.
std::size_t first_guess(std::size_t body_bytes, std::size_t max_bytes) {
  return std::min(max_bytes, std::max<std::size_t>(4 * body_bytes, 64 * 1024));
}

}  // namespace

Decompressor::Decompressor() {
  LZ4F_dctx* ctx = nullptr;
  if (LZ4F_isError(LZ4F_createDecompressionContext(&ctx, LZ4F_VERSION)))
    throw CodecError("cannot create an LZ4 context");
  lz4_ = ctx;
  zstd_ = ZSTD_createDCtx();
  if (zstd_ == nullptr) throw CodecError("cannot create a ZSTD context");
}

Decompressor::~Decompressor() {
  LZ4F_freeDecompressionContext(lz4_);
  ZSTD_freeDCtx(zstd_);
}

void Decompressor::grow(std::size_t at_least, std::size_t keep, std::size_t max_bytes) {
  if (at_least > max_bytes)
    throw CodecError("packet decompresses to more than " + std::to_string(max_bytes) + " bytes");
  if (buffer_.size() >= at_least) return;
  const std::size_t size = std::min(max_bytes, std::max(at_least, 2 * buffer_.size()));
  buffer_.resize(keep);  // a reallocation copies only what is kept
  buffer_.resize(size);
}

std::string_view Decompressor::run(Aedat4Compression c, std::string_view body, std::size_t max_bytes) {
  switch (c) {
    case Aedat4Compression::none:
      if (body.size() > max_bytes) throw CodecError("packet larger than " + std::to_string(max_bytes) + " bytes");
      return body;
    case Aedat4Compression::lz4:
    case Aedat4Compression::lz4_high: {
      if (lz4_dirty_) {
        // After a frame left unfinished a reset is not enough (lz4 1.9.4 keeps the content size
        // it still expected, and a next frame that declares none fails on it): a fresh context.
        LZ4F_dctx* fresh = nullptr;
        if (LZ4F_isError(LZ4F_createDecompressionContext(&fresh, LZ4F_VERSION)))
          throw CodecError("cannot create an LZ4 context");
        LZ4F_freeDecompressionContext(lz4_);
        lz4_ = fresh;
      }
      LZ4F_resetDecompressionContext(lz4_);
      lz4_dirty_ = true;  // until the frame ends
      grow(first_guess(body.size(), max_bytes), 0, max_bytes);
      std::size_t in_pos = 0, produced = 0;
      for (;;) {
        if (produced == usable(max_bytes)) grow(produced + 1, produced, max_bytes);
        std::size_t dst = usable(max_bytes) - produced, src = body.size() - in_pos;
        const std::size_t hint =
            LZ4F_decompress(lz4_, buffer_.data() + produced, &dst, body.data() + in_pos, &src, nullptr);
        if (LZ4F_isError(hint)) throw CodecError(std::string("LZ4: ") + LZ4F_getErrorName(hint));
        in_pos += src;
        produced += dst;
        if (hint == 0) break;  // frame complete
        if (in_pos == body.size() && dst == 0) throw CodecError("LZ4: frame truncated");
      }
      // A body is one frame: bytes after it mean a damaged header that ended the frame early.
      lz4_dirty_ = false;
      if (in_pos != body.size()) throw CodecError("LZ4: bytes after the end of the frame");
      return {buffer_.data(), produced};
    }
    case Aedat4Compression::zstd:
    case Aedat4Compression::zstd_high: {
      ZSTD_DCtx_reset(zstd_, ZSTD_reset_session_only);
      const unsigned long long declared = ZSTD_getFrameContentSize(body.data(), body.size());
      const bool known = declared != ZSTD_CONTENTSIZE_UNKNOWN && declared != ZSTD_CONTENTSIZE_ERROR;
      if (known && declared > max_bytes)
        throw CodecError("packet decompresses to more than " + std::to_string(max_bytes) + " bytes");
      grow(known ? std::max<std::size_t>(static_cast<std::size_t>(declared), 1) : first_guess(body.size(), max_bytes),
           0, max_bytes);
      ZSTD_inBuffer in{body.data(), body.size(), 0};
      std::size_t produced = 0;
      for (;;) {
        if (produced == usable(max_bytes)) grow(produced + 1, produced, max_bytes);
        ZSTD_outBuffer o{buffer_.data() + produced, usable(max_bytes) - produced, 0};
        const std::size_t r = ZSTD_decompressStream(zstd_, &o, &in);
        if (ZSTD_isError(r)) throw CodecError(std::string("ZSTD: ") + ZSTD_getErrorName(r));
        produced += o.pos;
        if (r == 0) break;  // frame complete
        if (in.pos == in.size && o.pos < o.size) throw CodecError("ZSTD: frame truncated");
      }
      if (in.pos != in.size) throw CodecError("ZSTD: bytes after the end of the frame");
      return {buffer_.data(), produced};
    }
  }
  throw CodecError("unknown compression " + std::to_string(static_cast<int>(c)));
}

Compressor::Compressor(bool checksums) : checksums_(checksums) {
  zstd_ = ZSTD_createCCtx();
  if (zstd_ == nullptr) throw CodecError("cannot create a ZSTD context");
}

Compressor::~Compressor() { ZSTD_freeCCtx(zstd_); }

void Compressor::run(Aedat4Compression c, std::string_view in, std::vector<char>& out) {
  switch (c) {
    case Aedat4Compression::none:
      out.assign(in.begin(), in.end());
      return;
    case Aedat4Compression::lz4:
    case Aedat4Compression::lz4_high: {
      LZ4F_preferences_t prefs;
      std::memset(&prefs, 0, sizeof prefs);
      prefs.compressionLevel = c == Aedat4Compression::lz4 ? 0 : LZ4HC_CLEVEL_DEFAULT;
      prefs.frameInfo.contentSize = in.size();
      prefs.frameInfo.contentChecksumFlag = checksums_ ? LZ4F_contentChecksumEnabled : LZ4F_noContentChecksum;
      out.resize(LZ4F_compressFrameBound(in.size(), &prefs));
      const std::size_t n = LZ4F_compressFrame(out.data(), out.size(), in.data(), in.size(), &prefs);
      if (LZ4F_isError(n)) throw CodecError(std::string("LZ4: ") + LZ4F_getErrorName(n));
      out.resize(n);
      return;
    }
    case Aedat4Compression::zstd:
    case Aedat4Compression::zstd_high: {
      out.resize(ZSTD_compressBound(in.size()));
      ZSTD_CCtx_reset(zstd_, ZSTD_reset_session_and_parameters);
      ZSTD_CCtx_setParameter(zstd_, ZSTD_c_compressionLevel, c == Aedat4Compression::zstd ? 3 : 19);
      ZSTD_CCtx_setParameter(zstd_, ZSTD_c_checksumFlag, checksums_ ? 1 : 0);
      const std::size_t n = ZSTD_compress2(zstd_, out.data(), out.size(), in.data(), in.size());
      if (ZSTD_isError(n)) throw CodecError(std::string("ZSTD: ") + ZSTD_getErrorName(n));
      out.resize(n);
      return;
    }
  }
  throw CodecError("unknown compression " + std::to_string(static_cast<int>(c)));
}

}  // namespace evalt::aedat4
