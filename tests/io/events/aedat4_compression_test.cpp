#include <gtest/gtest.h>

#include <string>
#include <vector>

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

}  // namespace
}  // namespace evalt
