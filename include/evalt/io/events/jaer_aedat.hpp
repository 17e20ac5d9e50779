#pragma once
/// @file
/// AEDAT 2.0 and AEDAT 3.1 files, as jAER and libcaer/cAER record them from DAVIS cameras.
///
/// - **AEDAT 2.0** (jAER): `#` header lines, the first `#!AER-DAT2.0`, one naming the chip class
///   (`# AEChip: eu.seebetter.ini.chips.davis.DAVIS240C`); then big-endian records of an int32
///   address and an int32 timestamp (microseconds). A DAVIS address is a DVS event (bit 31 clear:
///   y in bits 22-30, x in bits 12-21, polarity in bit 11, bits 11-10 = 01 an external input),
///   an APS sample (bit 31 set) or an IMU word (bit 31 and bits 11-10 set: the sample type 0-6 in
///   bits 28-30, a 16-bit two's-complement value in bits 12-27). Seven IMU words, types 0 to 6
///   (accel x, y, z, temperature, gyro x, y, z), make one IMU sample. DAVIS240 and DAVIS346 share
///   this layout; only the sensor size differs.
/// - **AEDAT 3.1** (libcaer): the lines `#!AER-DAT3.1`, `#Format: RAW`, `#Source N: DEVICE`,
///   `#Start-Time: ...`, `#!END-HEADER`; then packets, each a 28-byte little-endian header (int16
///   type, int16 source, int32 event size, TS offset, TS overflow, capacity, number, valid) and
///   capacity x size bytes of events. Type 1 (polarity: data word with valid bit 0, polarity bit
///   1, y in bits 2-16, x in bits 17-31; int32 timestamp), 3 (IMU6: info word, timestamp, then
///   floats accel x, y, z in g, gyro x, y, z in deg/s, temperature) and 0 (special: timestamp
///   wraps and resets) are decoded; frames and other types are skipped and counted.
///
/// Pixel convention: evalt's (0, 0) is the top-left pixel, y the row from the top. AEDAT 3.1
/// stores it so. jAER's DAVIS words count both axes the other way (jAER's own decoder shows the
/// word's x mirrored, `width - 1 - x`, and puts y = 0 at the bottom of its display), so an AEDAT 2.0
/// word's (x, y) is read as (width - 1 - x, height - 1 - y).

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <opencv2/core/types.hpp>

#include "evalt/core/event.hpp"
#include "evalt/core/event_source.hpp"
#include "evalt/core/samples.hpp"

namespace evalt {

/// Which jAER/libcaer AEDAT version a file is.
enum class JaerAedatVersion { v2_0, v3_1 };

/// "2.0" or "3.1".
std::string_view to_string(JaerAedatVersion v) noexcept;

/// The version whose line the bytes begin with (`#!AER-DAT2.0` or `#!AER-DAT3.1`, then CR LF or
/// LF); nothing for anything else, AEDAT 4.0 (`#!AER-DAT4.0`, read by `Aedat4Reader`) included.
/// 14 bytes are enough to decide.
std::optional<JaerAedatVersion> jaer_aedat_version(std::span<const std::uint8_t> first_bytes) noexcept;
/// True when `jaer_aedat_version` knows the bytes: the cheap content check for dispatch.
bool is_jaer_aedat(std::span<const std::uint8_t> first_bytes) noexcept;

/// The DAVIS sensors whose geometry the reader knows.
enum class JaerChip {
  from_file,  ///< the header's `# AEChip:` (2.0) or `#Source` (3.1) line says
  davis240,   ///< 240 x 180 (DAVIS240A/B/C)
  davis346,   ///< 346 x 260 (DAVIS346A/B/C, cBSI, ...)
};

/// JaerAedatReader's parameters.
struct JaerAedatReaderConfig {
  /// The sensor, when the header does not name a known one (or names it wrongly).
  JaerChip chip = JaerChip::from_file;
  /// The sensor size, overriding the chip's; {0, 0}: the chip's. An event outside it is an error.
  cv::Size resolution{0, 0};
  /// Read what is whole of a truncated file (a record or packet cut by the end) instead of
  /// failing on it; `salvage_summary()` says what was left.
  bool salvage = false;
  /// Readout jitter tolerated, microseconds, >= 0: an event (or IMU sample) up to this much older
  /// than the newest so far is clamped to it; older is an error at its byte offset.
  std::int64_t reorder_tolerance_us = 1000;
  /// AEDAT 2.0 has no timestamp-reset marker: jAER jumps back to the new, older time when the
  /// camera's clock was reset. True takes a step back beyond the tolerance as such a reset and
  /// continues the timeline from the newest time; false (the default) refuses it.
  bool stitch_timestamp_resets = false;
  /// AEDAT 2.0 IMU words are raw MPU-6150 counts: the full-scale settings at recording give their
  /// scale. jAER's defaults: +-1000 deg/s (32.8 counts per deg/s) and +-8 g (4096 counts per g).
  /// Gyro: 250, 500, 1000 or 2000 deg/s; accel: 2, 4, 8 or 16 g.
  int gyro_full_scale_deg_s = 1000;
  int accel_full_scale_g = 8;
  /// Events per batch handed out by `read`, >= 1.
  std::size_t batch_size = 1 << 16;
};

/// What a pass over the file met besides the events it handed out.
struct JaerAedatCounts {
  std::int64_t events = 0;            ///< polarity events handed out
  std::int64_t on_events = 0;         ///< of which ON
  std::int64_t reordered = 0;         ///< events and IMU samples clamped within the tolerance
  std::int64_t invalid = 0;           ///< 3.1: polarity and IMU events whose valid bit is 0
  std::int64_t aps_samples = 0;       ///< 2.0: APS (frame) ADC samples skipped
  std::int64_t frames = 0;            ///< 3.1: frame events skipped
  std::int64_t imu_samples = 0;       ///< whole IMU samples met
  std::int64_t imu_incomplete = 0;    ///< 2.0: IMU words not in a whole run of types 0-6, skipped
  std::int64_t special = 0;           ///< 2.0 external inputs; 3.1 special events (wraps, resets, triggers)
  std::int64_t timestamp_resets = 0;  ///< 3.1 reset events, 2.0 stitched resets
  std::int64_t other = 0;             ///< 3.1: events of other types or sources, skipped
  std::int64_t packets = 0;           ///< 3.1: packets read
};

/// What `JaerAedatReader::describe` finds in a whole pass.
struct JaerAedatInfo {
  JaerAedatVersion version = JaerAedatVersion::v2_0;
  std::string device;  ///< the AEChip class (2.0) or the source's device (3.1)
  cv::Size resolution{0, 0};
  JaerAedatCounts counts;
  std::int64_t first_t = 0, last_t = 0;          ///< of the events, microseconds; meaningful when events > 0
  std::int64_t imu_first_t = 0, imu_last_t = 0;  ///< of the IMU samples
  std::string salvaged;                          ///< with salvage: what was not whole; else empty
};

/// Reads an AEDAT 2.0 or 3.1 file in constant memory (one block at a time), in batches.
///
/// The header names the version and the device. Errors are one `InputError` with the byte
/// offset: an unknown or missing version line, a header line longer than 1 MiB, an unknown
/// chip without `Config::chip`, a record or packet cut by the end of the file (unless
/// `salvage`), a packet header with impossible sizes or counts, an event outside the sensor,
/// time going back beyond the tolerance, a non-finite or implausible IMU value.
class JaerAedatReader final : public EventSource {
public:
  using Config = JaerAedatReaderConfig;

  /// Opens the file and reads its header. Throws `InputError`, or `ConfigError` for a bad config.
  explicit JaerAedatReader(const std::filesystem::path& path, Config config = {});
  ~JaerAedatReader() override;
  JaerAedatReader(JaerAedatReader&&) noexcept;
  JaerAedatReader& operator=(JaerAedatReader&&) noexcept;

  /// Replaces `batch` with the next events (at most `batch_size`); false, with `batch` empty, at
  /// the end.
  bool read(EventBuffer& batch) override;

  JaerAedatVersion version() const noexcept;
  /// The AEChip class name (2.0) or the event source's device (3.1), as the header gives it.
  const std::string& device() const noexcept;
  cv::Size resolution() const noexcept;
  /// What the reading so far met.
  const JaerAedatCounts& counts() const noexcept;
  /// Every IMU sample of the file, in rad/s and m/s^2 (the IMU chip's own axes), in time order:
  /// a separate pass over the file, which leaves the event reading where it is.
  std::vector<ImuSample> imu() const;
  /// With `salvage`: what was not whole ("byte 1234: truncated file: ..."); else empty.
  const std::string& salvage_summary() const noexcept;

  /// A whole pass over the file: counts, time spans, geometry. Throws like the reader.
  static JaerAedatInfo describe(const std::filesystem::path& path, Config config = {});

private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace evalt
