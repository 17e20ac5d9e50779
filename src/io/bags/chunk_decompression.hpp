#pragma once
// The chunk codecs of ROS 1 bags: bzip2 streams (libbz2) and roslz4's LZ4 frames (liblz4's
// frame decoder: roslz4 writes standard LZ4 frames, with independent blocks and a content
// checksum).

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace evalt::ros1 {

/// Decompresses chunks, reusing its buffers and its LZ4 context.
class ChunkDecompressor {
public:
  ChunkDecompressor();
  ~ChunkDecompressor();
  ChunkDecompressor(const ChunkDecompressor&) = delete;
  ChunkDecompressor& operator=(const ChunkDecompressor&) = delete;

  /// Decompresses `compressed` (`compression` "bz2" or "lz4") into `out`, which must come out
  /// exactly `size` bytes. Returns empty on success, else why not.
  std::string decompress(const std::string& compression, std::span<const std::uint8_t> compressed, std::size_t size,
                         std::vector<std::uint8_t>& out);

private:
  void* lz4_ = nullptr;
};

}  // namespace evalt::ros1
