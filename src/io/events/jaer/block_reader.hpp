#pragma once
// A file read in blocks through one reused buffer: the AEDAT 2.0 and 3.1 decoders look at a few
// bytes at a time, and their memory must not grow with the file.

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

namespace evalt::jaer {

class BlockReader {
public:
  static constexpr std::size_t capacity = (1u << 20) + (64u << 10);  // a header line of 1 MiB fits
  static constexpr std::size_t block = 256u << 10;                   // grown to `capacity` only for long lines

  BlockReader() = default;
  BlockReader(const BlockReader&) = delete;
  BlockReader& operator=(const BlockReader&) = delete;
  ~BlockReader() { close(); }

  /// Takes over `file` (opened and sized by `open_seekable`), positioned anywhere.
  void reset(std::FILE* file, std::int64_t size) {
    close();
    file_ = file;
    size_ = size;
    // A small file gets a small buffer: opening many (tests, fuzzing) stays cheap.
    buffer_.resize(static_cast<std::size_t>(std::clamp<std::int64_t>(size, 4096, block)));
    begin_ = end_ = 0;
    base_ = 0;
    std::fseek(file_, 0, SEEK_SET);
  }
  void close() noexcept {
    if (file_ != nullptr) std::fclose(file_);
    file_ = nullptr;
  }

  /// Byte offset of `data()[0]` in the file.
  std::int64_t offset() const noexcept { return base_ + static_cast<std::int64_t>(begin_); }
  /// Bytes of the file from `offset()` on.
  std::int64_t left_in_file() const noexcept { return size_ - offset(); }
  std::size_t available() const noexcept { return end_ - begin_; }
  const std::uint8_t* data() const noexcept { return buffer_.data() + begin_; }

  /// Makes at least `n` (<= capacity) bytes available unless the file ends first; returns how
  /// many are. Throws `std::runtime_error` text for the caller to wrap when reading fails.
  std::size_t fill(std::size_t n) {
    if (available() >= n) return available();
    if (begin_ > 0) {  // keep the tail, read behind it
      std::memmove(buffer_.data(), buffer_.data() + begin_, available());
      base_ += static_cast<std::int64_t>(begin_);
      end_ -= begin_;
      begin_ = 0;
    }
    if (n > buffer_.size()) buffer_.resize(std::min(capacity, std::max(n, 2 * buffer_.size())));
    while (end_ < n && end_ < buffer_.size()) {
      const std::size_t got = std::fread(buffer_.data() + end_, 1, buffer_.size() - end_, file_);
      if (got == 0) {
        failed_ = std::ferror(file_) != 0;
        break;
      }
      end_ += got;
    }
    return available();
  }
  bool read_failed() const noexcept { return failed_; }

  void consume(std::size_t n) noexcept { begin_ += std::min(n, available()); }

  /// Skips `n` bytes; false when the file ends first (then positioned at its end).
  bool skip(std::int64_t n) {
    if (n <= static_cast<std::int64_t>(available())) {
      begin_ += static_cast<std::size_t>(n);
      return true;
    }
    const std::int64_t target = offset() + n;
    if (target > size_) {
      seek(size_);
      return false;
    }
    seek(target);
    return true;
  }

private:
  void seek(std::int64_t to) {
    std::fseek(file_, static_cast<long>(to), SEEK_SET);
    base_ = to;
    begin_ = end_ = 0;
  }

  std::FILE* file_ = nullptr;
  std::int64_t size_ = 0;
  std::vector<std::uint8_t> buffer_;
  std::size_t begin_ = 0, end_ = 0;
  std::int64_t base_ = 0;  // file offset of buffer_[0]
  bool failed_ = false;
};

inline std::uint32_t load_be32(const std::uint8_t* p) noexcept {
  return (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) | (std::uint32_t{p[2]} << 8) | std::uint32_t{p[3]};
}
inline std::uint32_t load_le32(const std::uint8_t* p) noexcept {
  return std::uint32_t{p[0]} | (std::uint32_t{p[1]} << 8) | (std::uint32_t{p[2]} << 16) | (std::uint32_t{p[3]} << 24);
}
inline std::int16_t load_le16s(const std::uint8_t* p) noexcept {
  return static_cast<std::int16_t>(static_cast<std::uint16_t>(p[0] | (p[1] << 8)));
}
inline float load_le_float(const std::uint8_t* p) noexcept {
  const std::uint32_t bits = load_le32(p);
  float f;
  std::memcpy(&f, &bits, 4);
  return f;
}

}  // namespace evalt::jaer
