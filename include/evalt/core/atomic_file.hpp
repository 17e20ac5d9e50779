#pragma once
/// @file
/// Output files that appear under their final name only when complete, and never replace what
/// they must not: a device or a FIFO is written in place, a symbolic link is followed.

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <span>
#include <string_view>

namespace evalt {

/// Writes an output so that a reader of its path never sees it partial:
/// - a new path or an existing regular file: to a temporary file beside it,
///   `<path>.partial-<16 random hex digits>`, created exclusively (a file or link planted at
///   the name beforehand is never opened), renamed over the target on `commit()`;
/// - a symbolic link: the same for the file the link points to (the link itself stays); a
///   loop of links is an error;
/// - an existing device, FIFO or socket (`/dev/stdout`, a pipe a reader waits on): in place,
///   streaming, never renamed over, never removed. A FIFO is opened once a reader has opened
///   it, and is an error after 10 s without one.
/// Destroyed without `commit()` (an exception, a bad input found half-way), it removes the
/// temporary file.
class AtomicOutputFile {
public:
  /// Opens the output. Throws `InputError` naming `path` when it cannot be created (missing
  /// folder, no permission, a folder in the way).
  explicit AtomicOutputFile(std::filesystem::path path);
  ~AtomicOutputFile();
  AtomicOutputFile(const AtomicOutputFile&) = delete;
  AtomicOutputFile& operator=(const AtomicOutputFile&) = delete;

  /// Appends bytes; throws `InputError` on a write error (disk full).
  void write(std::string_view bytes);
  /// Overwrites bytes already written at `offset` (a header patched at the end), then
  /// continues appending at the end. Throws `InputError` on failure, and on a stream output
  /// (see `seekable`).
  void write_at(std::int64_t offset, std::string_view bytes);
  /// Flushes, closes and renames onto the final path. Throws `InputError` on failure.
  void commit();

  /// False for an output written in place to a device or FIFO: `write_at` cannot work there.
  bool seekable() const noexcept { return !in_place_; }
  const std::filesystem::path& path() const noexcept { return path_; }

private:
  std::filesystem::path path_;       // as given (messages)
  std::filesystem::path target_;     // what is replaced: `path_`, or the file a link points to
  std::filesystem::path temp_path_;  // empty when written in place
  std::FILE* file_ = nullptr;
  bool in_place_ = false;
  int cleanup_slot_ = -1;
};

/// Checks now that `path` can be written the way `AtomicOutputFile` writes it (its folder
/// exists and takes a new file; the path is not a folder), so that a long run fails before its
/// work rather than after it. Throws `InputError` naming the path; leaves nothing behind.
void check_output_path(const std::filesystem::path& path);

/// `check_output_path` for each of `outputs` (empty paths are skipped), after checking that no
/// two of them are one file and that none is one of `inputs` (whatever the spelling or the
/// links on the way): throws `InputError` naming the output.
void check_outputs(std::span<const std::filesystem::path> outputs, std::span<const std::filesystem::path> inputs = {});

/// For a program (not a library: flight code has its own handlers): on SIGINT or SIGTERM,
/// removes the temporary files of every `AtomicOutputFile` still open, then exits with 128 +
/// the signal (130, 143), as a shell reports an interrupted command. A signal the process
/// was started ignoring stays ignored.
void remove_partial_outputs_on_interrupt();

}  // namespace evalt
