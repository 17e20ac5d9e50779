#pragma once
/// @file
/// Telemetry logs (`.tlog`) as QGroundControl and MAVProxy write and replay them: for each
/// frame, the time it went out or came in (8 bytes, big-endian, microseconds; those tools use
/// the Unix epoch, evalt the flight's own clock, which for DV recordings is the same), then the
/// frame's bytes as on the wire. Nothing else: no header, no index.

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <span>
#include <string>

#include "evalt/core/atomic_file.hpp"
#include "evalt/mavlink/frame.hpp"

namespace evalt::mavlink {

/// Writes a `.tlog`; the file appears complete on `commit()` (`AtomicOutputFile`).
class TlogWriter {
public:
  /// Throws `InputError` when the path cannot be written.
  explicit TlogWriter(std::filesystem::path path);
  /// One frame, stamped `t_us` (>= 0); throws `InputError` on a write error or a negative time.
  void write(std::int64_t t_us, std::span<const std::uint8_t> frame);
  void commit();
  std::int64_t frames() const noexcept { return frames_; }

private:
  AtomicOutputFile out_;
  std::int64_t frames_ = 0;
};

/// One record of a `.tlog`.
struct TlogRecord {
  std::int64_t t_us = 0;
  Frame frame;
  std::int64_t offset = 0;  ///< of the record's time stamp in the file, bytes
};

/// Reads a `.tlog` record by record. Strict: every record must hold exactly one frame with a
/// good checksum, of a message `crc_extra` knows; anything else, or a file cut inside a record,
/// throws `InputError` naming the file and the record's byte offset.
class TlogReader {
public:
  TlogReader(std::filesystem::path path, CrcExtraLookup crc_extra);
  /// The next record; false at the end of the file.
  bool next(TlogRecord& record);

private:
  std::filesystem::path path_;
  std::ifstream in_;
  CrcExtraLookup crc_extra_;
  std::int64_t offset_ = 0;
};

/// What `evalt info` says of a `.tlog`.
struct TlogInfo {
  std::int64_t bytes = 0;
  std::int64_t records = 0;                        ///< time stamp and frame, whatever the frame
  std::map<std::uint32_t, std::int64_t> messages;  ///< good frames (and unknown ones) by message id
  std::int64_t bad_checksums = 0;                  ///< frames of known messages that failed theirs
  std::int64_t unknown = 0;                        ///< frames of messages evalt does not know: unchecked
  std::int64_t first_us = 0, last_us = 0;          ///< the records' time stamps, with records > 0
  std::int64_t backwards = 0;                      ///< records stamped before the one before them
  /// Where the records stop being a `.tlog` (no start byte, a cut record, a time past 2^63),
  /// and why; -1 and empty when the file is whole.
  std::int64_t damaged_at = -1;
  std::string damage;
};

/// True when `path` is named `.tlog` (any case), or its first record holds a frame with a
/// good checksum: a `.tlog` has no magic of its own. False when it cannot be read.
bool looks_like_tlog(const std::filesystem::path& path);

/// Reads every record of the `.tlog` at `path` and counts it (tolerant, where `TlogReader` is
/// strict: a bad checksum is counted, and the first damage ends the count). Throws
/// `InputError` when the file cannot be opened.
TlogInfo describe_tlog(const std::filesystem::path& path);
/// The description as text (one "key: value" line each, as for event files) and as JSON.
std::string tlog_info_text(const std::string& name, const TlogInfo& info);
std::string tlog_info_json(const std::string& name, const TlogInfo& info);

}  // namespace evalt::mavlink
