#pragma once
/// @file
/// One reader for every event recording evalt reads, its format told by its first bytes (see
/// `event_file_format.hpp`): AEDAT4; jAER AEDAT 2.0 and 3.1; Prophesee RAW (EVT 2.0, 2.1, 3.0)
/// and DAT; ROS 1 bags, ROS 2 MCAP and SQLite bags; text (CSV with header, or TXT in seconds).

#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core/types.hpp>

#include "evalt/core/event.hpp"
#include "evalt/core/event_source.hpp"
#include "evalt/core/samples.hpp"
#include "evalt/io/events/event_file_format.hpp"

namespace evalt {

/// How `EventFileReader` reads a file.
struct EventFileOptions {
  /// Enforced on text files when given (the binary formats declare theirs).
  std::optional<cv::Size> resolution = std::nullopt;
  /// The binary formats: read what is whole of a truncated or damaged file instead of failing
  /// (see `Aedat4ReaderConfig::salvage`).
  bool salvage = false;
  /// With `salvage`: told once, when the events end, how much was salvaged; not called when the
  /// file was whole.
  std::function<void(const std::string& summary)> on_salvaged = {};
  /// ROS bags: the topics to read, by name. Empty: the one topic of a type evalt decodes for
  /// that role, when there is exactly one (none: no such stream; several: a `ConfigError`
  /// naming them).
  std::string events_topic = {}, imu_topic = {}, pose_topic = {};
  /// AEDAT4 and text files: threads that decode, the calling one included, 1..64 (see
  /// `Aedat4ReaderConfig::io_threads`, `CsvEventReaderConfig::io_threads`); the same events
  /// and errors whatever the number. 1 decodes on the calling thread. The other formats
  /// ignore it.
  int io_threads = 1;
};

class EventFileReader final : public EventSource {
public:
  /// Opens `path`. An AEDAT4 file must declare an event stream. Throws `InputError`.
  explicit EventFileReader(const std::filesystem::path& path, EventFileOptions options = {});
  ~EventFileReader() override;
  EventFileReader(EventFileReader&&) noexcept;
  EventFileReader& operator=(EventFileReader&&) noexcept;

  /// Replaces `batch` with the next events; false at the end.
  bool read(EventBuffer& batch) override;
  /// The sensor size the file declares (a ROS bag: its event messages), or that was given;
  /// {0, 0} when unknown.
  cv::Size resolution() const noexcept;
  /// True when the size comes from the file, not from `EventFileOptions::resolution`.
  bool resolution_declared() const noexcept;
  EventFileFormat format() const noexcept;
  bool is_aedat4() const noexcept { return format() == EventFileFormat::aedat4; }
  /// The IMU samples the file carries (AEDAT4 `imu` stream, jAER IMU6 samples, a bag's IMU
  /// topic), converted to SI, in time order; empty when it has none. A separate pass over the
  /// file: the events read on where they were.
  std::vector<ImuSample> imu();
  /// The poses a ROS bag's pose topic carries; empty for the other formats.
  std::vector<PoseSample> poses();

private:
  struct State;
  std::unique_ptr<State> state_;
};

/// True when `path` names an AEDAT4 file (by extension).
bool is_aedat4_path(const std::filesystem::path& path);

/// Throws `ConfigError` when `given` is set and `reader`, a binary recording, declares another
/// size: the size would be ignored for it.
void check_given_resolution(const std::filesystem::path& in, const EventFileReader& reader,
                            const std::optional<cv::Size>& given);
/// Throws `InputError` naming `in` when `size` is larger than an AEDAT4 file can declare.
void check_fits_aedat4(const std::filesystem::path& in, cv::Size size);

/// `convert_event_file`'s choices.
struct EventFileConversion {
  std::string compression = "lz4";  ///< AEDAT4 output: none, lz4, lz4-high, zstd, zstd-high
  /// The sensor size: enforced on text input, and declared by AEDAT4 output. Unset: what the
  /// input declares, else the bounding box of its events (a first pass over it).
  std::optional<cv::Size> resolution;
  bool salvage = false;                                              ///< as `EventFileOptions::salvage`
  std::function<void(const std::string& summary)> on_salvaged = {};  ///< as `EventFileOptions::on_salvaged`
  std::string events_topic = {}, imu_topic = {}, pose_topic = {};    ///< as `EventFileOptions`'
  int io_threads = 1;                                                ///< as `EventFileOptions::io_threads`
};

/// Converts the events of any recording `EventFileReader` reads to AEDAT4, CSV or TXT, by the
/// output's extension (`.aedat4`, `.csv`, `.txt`; any other is a `ConfigError`), streaming in
/// constant memory. To AEDAT4, the input's IMU samples go into its IMU stream. Throws `InputError` (bad input, an
/// unwritable output) or `ConfigError` (a bad choice); the output appears only when complete.
void convert_event_file(const std::filesystem::path& in, const std::filesystem::path& out,
                        const EventFileConversion& conversion = {});

}  // namespace evalt
