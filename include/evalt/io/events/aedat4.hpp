#pragma once
/// @file
/// AEDAT 4.0 files, as iniVation's DV software and dv-processing record them from DVXplorer and
/// DAVIS cameras: reader (events in batches, IMU, triggers, the file data table) and writer.
///
/// Layout (little-endian): the line `#!AER-DAT4.0\r\n`; a size-prefixed flatbuffer "IOHE"
/// (compression, position of the data table, an XML description of the streams); packets, each
/// an 8-byte header (int32 stream id, int32 body size) and a body that is one LZ4 or ZSTD frame
/// (or raw bytes) holding a size-prefixed flatbuffer ("EVTS", "IMUS", "TRIG", "FRME", ...);
/// then, at the header's data-table position, the compressed "FTAB" index of all packets.
/// DV's IMU units are g and deg/s; this module converts them to m/s^2 and rad/s both ways.

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <opencv2/core/mat.hpp>
#include <opencv2/core/types.hpp>

#include "evalt/core/atomic_file.hpp"
#include "evalt/core/event.hpp"
#include "evalt/core/samples.hpp"

namespace evalt {
namespace aedat4 {
class Compressor;
}

/// Packet body compression, as numbered in the IOHeader.
enum class Aedat4Compression : std::int32_t { none = 0, lz4 = 1, lz4_high = 2, zstd = 3, zstd_high = 4 };

/// Parses "none", "lz4", "lz4-high", "zstd", "zstd-high"; throws `ConfigError` otherwise.
Aedat4Compression parse_aedat4_compression(std::string_view name);
std::string_view to_string(Aedat4Compression c) noexcept;

/// One stream of the file, from the IOHeader's XML.
struct Aedat4Stream {
  std::int32_t id = 0;
  std::string name;           ///< `originalOutputName`: "events", "imu", "frames", "triggers", ...
  std::string type;           ///< `typeIdentifier`: "EVTS", "IMUS", "FRME", "TRIG", ...
  cv::Size resolution{0, 0};  ///< `sizeX`, `sizeY` when given (event and frame streams)
  std::string source;         ///< camera, e.g. "DAVIS346_00000104"
};

/// One packet: from the file data table, or found by a linear scan.
struct Aedat4Packet {
  std::int64_t body_offset = 0;  ///< byte offset of the body; its header starts 8 bytes earlier
  std::int32_t stream_id = 0;
  std::int32_t size = 0;                ///< body bytes
  std::int64_t elements = -1;           ///< from the data table; -1 when unknown
  std::int64_t t_start = 0, t_end = 0;  ///< from the data table, microseconds
};

/// A trigger or special signal.
struct Aedat4Trigger {
  std::int64_t t = 0;  ///< microseconds
  std::int8_t type = 0;
};

/// An APS frame (a DAVIS camera's intensity image).
struct Aedat4Frame {
  std::int64_t t = 0;  ///< microseconds
  std::int64_t exposure_begin_t = 0, exposure_end_t = 0;
  cv::Point offset{0, 0};  ///< of a region of interest in the sensor
  cv::Mat image;           ///< CV_8U or CV_16U, 1, 3 (BGR) or 4 (BGRA) channels
};

/// Aedat4Reader's parameters.
struct Aedat4ReaderConfig {
  /// The event stream to read, by name ("events") or id ("0"); empty: the first EVTS stream.
  std::string event_stream = {};
  /// Read what is whole of a damaged or truncated file instead of failing on it: a declared
  /// data table that is missing (the file was cut) or damaged gives way to a linear scan, and a
  /// damaged packet is skipped and counted. `salvage_summary()` says how much was read.
  bool salvage = false;
  /// Event timestamps may go back by at most this much (then clamped); more is an error.
  std::int64_t reorder_tolerance_us = 1000;
  /// Threads that decode event packets (decompression, flatbuffer verification, the checks),
  /// the calling one included, 1..64. 1 decodes on the calling thread as it reads. N takes
  /// N - 1 of the process's decoding threads at the first read (started where too few are
  /// idle, and kept for later readers), which decode ahead, with the calling thread helping
  /// while it waits, and holds 2 decoded packets per thread. The events are the same, and so is
  /// the damage, raised when the reading reaches it. Each thread keeps its decoder's buffers
  /// (the largest packet it has read) for the next reader.
  int io_threads = 1;
};

/// Reads an AEDAT4 file in constant memory (one packet at a time, or two per decoding thread).
///
/// Damage is an `InputError` with the byte offset where it is (or, with `salvage`, a packet
/// skipped and counted):
/// - a header that declares a data table the file does not hold (a cut file), or a table that
///   does not decompress, whose entries do not tile the file, name an undeclared stream,
///   disagree with the packet headers or hold impossible counts or times;
/// - a packet that runs past the end of the file, does not decompress (frame checksums are
///   verified where the writer added them), fails flatbuffer verification, holds another count
///   or time span than its table entry, or has an event outside the stream's resolution.
/// A file whose header declares no table (position -1: a recording that was never closed) is
/// indexed by a linear scan. The format has no checksum of its own: a flipped bit in a packet
/// written without frame checksums (DV's) can change an event undetectably.
class Aedat4Reader final {
public:
  using Config = Aedat4ReaderConfig;

  /// Opens the file and reads its header and packet index. Throws `InputError`.
  explicit Aedat4Reader(const std::filesystem::path& path, Config config = {});
  ~Aedat4Reader();
  Aedat4Reader(Aedat4Reader&&) noexcept;
  Aedat4Reader& operator=(Aedat4Reader&&) noexcept;

  const std::vector<Aedat4Stream>& streams() const noexcept;
  Aedat4Compression compression() const noexcept;
  /// Every packet in file order.
  const std::vector<Aedat4Packet>& packets() const noexcept;
  /// True when the index came from a readable data table (else from a linear scan).
  bool has_data_table() const noexcept;
  /// The selected event stream; nullptr when the file has none.
  const Aedat4Stream* event_stream() const noexcept;
  /// The first stream of type IMUS; nullptr when none.
  const Aedat4Stream* imu_stream() const noexcept;

  /// Replaces `batch` with the events of the next packet of the event stream (in order);
  /// false, with `batch` empty, at the end.
  bool read_events(EventBuffer& batch);
  /// Positions the event reading at the first event at or after `t_us`, using the data table
  /// when there is one.
  void seek_events(std::int64_t t_us);

  /// Every IMU sample of the IMU stream, converted to rad/s and m/s^2 (IMU frame). Empty when
  /// the file has no IMU stream.
  std::vector<ImuSample> read_imu();
  /// Every trigger of the first TRIG stream.
  std::vector<Aedat4Trigger> read_triggers();
  /// The first FRME stream's frames one at a time, in file order: false at the end. A frame
  /// whose pixels do not fill its size, or that does not fit the stream's resolution, is damage.
  bool read_frame(Aedat4Frame& frame);

  /// Packets skipped as damaged so far (with `salvage`).
  std::int64_t damaged_packets() const noexcept;
  /// With `salvage`: how much was read and what was not whole ("salvaged 20000 events from 1
  /// whole event packets; byte 129466: truncated file: ..."); empty when the file was whole.
  std::string salvage_summary() const;

private:
  struct State;
  std::unique_ptr<State> state_;
};

/// Aedat4Writer's parameters.
struct Aedat4WriterConfig {
  Aedat4Compression compression = Aedat4Compression::lz4;
  cv::Size resolution{640, 480};           ///< written as the event stream's sizeX, sizeY
  std::string source = "evalt";            ///< written as the streams' `source`
  bool with_imu_stream = true;             ///< declare an IMU stream (id 1)
  std::size_t events_per_packet = 20'000;  ///< >= 1
  /// LZ4 and ZSTD frames carry a checksum of their content, which readers verify: damage to a
  /// packet cannot then decode silently. Verifying costs LZ4 decoding about a quarter of its
  /// speed (ZSTD: about 6 %).
  bool frame_checksums = true;
};

/// Writes events (stream 0, "events") and IMU samples (stream 1, "imu") as AEDAT 4.0, with the
/// data table. The file appears under its name only on `close()`.
class Aedat4Writer final {
public:
  using Config = Aedat4WriterConfig;

  explicit Aedat4Writer(const std::filesystem::path& path, Config config = {});
  ~Aedat4Writer();

  /// Appends events (ordered by time), any batch size.
  void write_events(EventView events);
  /// Appends IMU samples (rad/s, m/s^2), written as one packet per call.
  void write_imu(std::span<const ImuSample> samples);
  /// Flushes the last packet, writes the data table and moves the file into place.
  void close();

private:
  void flush_events();
  void write_packet(std::int32_t stream, std::string_view flatbuffer, std::int64_t elements, std::int64_t t0,
                    std::int64_t t1);

  Config config_;
  AtomicOutputFile file_;
  std::int64_t position_ = 0;
  std::int64_t header_size_ = 0;
  EventBuffer pending_;
  std::vector<Aedat4Packet> table_;
  std::vector<char> compressed_;
  std::unique_ptr<aedat4::Compressor> compressor_;
};

}  // namespace evalt
