#pragma once
/// @file
/// Output files that appear under their final name only when complete.

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string_view>

namespace evalt {

/// Writes to a temporary file beside the target and renames it over the target on `commit()`.
/// Destroyed without `commit()` (an exception, a bad input found half-way), it removes the
/// temporary file: a reader of the final path never sees partial output.
class AtomicOutputFile {
public:
  /// Opens `<path>.partial-<pid>` for writing. Throws `InputError` naming `path` when it
  /// cannot be created (missing folder, no permission).
  explicit AtomicOutputFile(std::filesystem::path path);
  ~AtomicOutputFile();
  AtomicOutputFile(const AtomicOutputFile&) = delete;
  AtomicOutputFile& operator=(const AtomicOutputFile&) = delete;

  /// Appends bytes; throws `InputError` on a write error (disk full).
  void write(std::string_view bytes);
  /// Overwrites bytes already written at `offset` (a header patched at the end), then
  /// continues appending at the end. Throws `InputError` on failure.
  void write_at(std::int64_t offset, std::string_view bytes);
  /// Flushes, closes and renames onto the final path. Throws `InputError` on failure.
  void commit();

  const std::filesystem::path& path() const noexcept { return path_; }

private:
  std::filesystem::path path_;
  std::filesystem::path temp_path_;
  std::FILE* file_ = nullptr;
};

/// Checks now that `path` can be written the way `AtomicOutputFile` writes it (its folder
/// exists and takes a new file; the path is not a folder), so that a long run fails before its
/// work rather than after it. Throws `InputError` naming the path; leaves nothing behind.
void check_output_path(const std::filesystem::path& path);

}  // namespace evalt
