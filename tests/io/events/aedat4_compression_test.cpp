#include <gtest/gtest.h>

#include <string>
#include <vector>

#include <lz4frame.h>
#include <zstd.h>

#include "io/events/aedat4/compression.hpp"

namespace evalt {
namespace {

/// `n` bytes that compress about a thousandfold: runs of one value, then the next.
std::string runs(std::size_t n) {
  std::string s(n, '\0');
  for (std::size_t i = 0; i < n; ++i) s[i] = static_cast<char>('a' + (i / 4096) % 26);
  return s;
}

TEST(Aedat4Compression, ABodyThatOutgrowsTheBufferMidFrameComesBackWhole) {
  for (const Aedat4Compression c : {Aedat4Compression::lz4, Aedat4Compression::zstd}) {
    aedat4::Compressor compressor(true);
    aedat4::Decompressor decompressor;
    // 3 MiB from a few KiB: LZ4 starts at 64 KiB and grows mid-frame, keeping what it made.
    const std::string big = runs(3u << 20), small = runs(1000);
    std::vector<char> packed;
    compressor.run(c, big, packed);
    ASSERT_LT(packed.size(), big.size() / 100);
    EXPECT_EQ(decompressor.run(c, {packed.data(), packed.size()}, 4u << 20), big);
    // The buffer stays, and a smaller body after it reads only its own bytes.
    compressor.run(c, small, packed);
    EXPECT_EQ(decompressor.run(c, {packed.data(), packed.size()}, 4u << 20), small);
    // Beyond the limit: refused, however it grows.
    compressor.run(c, big, packed);
    EXPECT_THROW(decompressor.run(c, {packed.data(), packed.size()}, 1u << 20), aedat4::CodecError);
  }
}

TEST(Aedat4Compression, AZstdFrameOfUnknownSizeGrowsMidFrameAndTheLimitHoldsToTheByte) {
  // The writer always records the content size; other writers may not (streaming).
  const std::string big = runs(3u << 20);
  ZSTD_CCtx* cctx = ZSTD_createCCtx();
  ASSERT_NE(cctx, nullptr);
  ASSERT_FALSE(ZSTD_isError(ZSTD_CCtx_setParameter(cctx, ZSTD_c_contentSizeFlag, 0)));
  std::vector<char> packed(ZSTD_compressBound(big.size()));
  const std::size_t n = ZSTD_compress2(cctx, packed.data(), packed.size(), big.data(), big.size());
  ZSTD_freeCCtx(cctx);
  ASSERT_FALSE(ZSTD_isError(n));
  packed.resize(n);
  ASSERT_EQ(ZSTD_getFrameContentSize(packed.data(), packed.size()), ZSTD_CONTENTSIZE_UNKNOWN);
  aedat4::Decompressor decompressor;
  EXPECT_EQ(decompressor.run(Aedat4Compression::zstd, {packed.data(), packed.size()}, big.size()), big);
  // The buffer now holds 3 MiB; a limit one byte short still refuses the same body.
  EXPECT_THROW(decompressor.run(Aedat4Compression::zstd, {packed.data(), packed.size()}, big.size() - 1),
               aedat4::CodecError);
  aedat4::Compressor compressor(false);
  std::vector<char> lz4;
  compressor.run(Aedat4Compression::lz4, big, lz4);
  EXPECT_EQ(decompressor.run(Aedat4Compression::lz4, {lz4.data(), lz4.size()}, big.size()), big);
  EXPECT_THROW(decompressor.run(Aedat4Compression::lz4, {lz4.data(), lz4.size()}, big.size() - 1), aedat4::CodecError);
}

TEST(Aedat4Compression, AFrameCutShortLeavesNothingForTheNextOne) {
  // A reader's decoder outlives its files: a frame that declared its size and failed midway
  // must not fail the next one, here one without a declared size (as DV writes them).
  const std::string first = runs(200'000), second = runs(150'000);
  aedat4::Compressor compressor(true);
  std::vector<char> sized;
  compressor.run(Aedat4Compression::lz4, first, sized);
  ASSERT_NE(sized[4] & 0x08, 0);  // the frame declares its content size
  LZ4F_preferences_t unsized_prefs{};
  std::vector<char> unsized(LZ4F_compressFrameBound(second.size(), &unsized_prefs));
  const std::size_t n =
      LZ4F_compressFrame(unsized.data(), unsized.size(), second.data(), second.size(), &unsized_prefs);
  ASSERT_FALSE(LZ4F_isError(n));
  unsized.resize(n);
  ASSERT_EQ(unsized[4] & 0x08, 0);
  aedat4::Decompressor decompressor;
  for (const std::size_t cut : {sized.size() / 3, sized.size() / 2, sized.size() - 5}) {
    EXPECT_THROW(decompressor.run(Aedat4Compression::lz4, {sized.data(), cut}, 1u << 20), aedat4::CodecError);
    EXPECT_EQ(decompressor.run(Aedat4Compression::lz4, {unsized.data(), unsized.size()}, 1u << 20), second) << cut;
  }
  // ZSTD the same way.
  compressor.run(Aedat4Compression::zstd, first, sized);
  ZSTD_CCtx* cctx = ZSTD_createCCtx();
  ASSERT_NE(cctx, nullptr);
  ASSERT_FALSE(ZSTD_isError(ZSTD_CCtx_setParameter(cctx, ZSTD_c_contentSizeFlag, 0)));
  unsized.resize(ZSTD_compressBound(second.size()));
  const std::size_t z = ZSTD_compress2(cctx, unsized.data(), unsized.size(), second.data(), second.size());
  ZSTD_freeCCtx(cctx);
  ASSERT_FALSE(ZSTD_isError(z));
  unsized.resize(z);
  for (const std::size_t cut : {sized.size() / 3, sized.size() - 5}) {
    EXPECT_THROW(decompressor.run(Aedat4Compression::zstd, {sized.data(), cut}, 1u << 20), aedat4::CodecError);
    EXPECT_EQ(decompressor.run(Aedat4Compression::zstd, {unsized.data(), unsized.size()}, 1u << 20), second) << cut;
  }
}

}  // namespace
}  // namespace evalt
