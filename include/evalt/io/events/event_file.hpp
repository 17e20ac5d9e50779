#pragma once
/// @file
/// One reader for every event file the contract names: AEDAT4 (by its `.aedat4` extension) or
/// text (CSV with header, or TXT in seconds, told apart by content).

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

namespace evalt {

/// How `EventFileReader` reads a file.
struct EventFileOptions {
  /// Enforced on text files when given (AEDAT4 files declare theirs).
  std::optional<cv::Size> resolution = std::nullopt;
  /// AEDAT4: read what is whole of a truncated or damaged file instead of failing (see
  /// `Aedat4ReaderConfig::salvage`).
  bool salvage = false;
  /// With `salvage`: told once, when the events end, how much was salvaged; not called when the
  /// file was whole.
  std::function<void(const std::string& summary)> on_salvaged = {};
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
  /// The sensor size the file declares (AEDAT4) or that was given; {0, 0} when unknown.
  cv::Size resolution() const noexcept;
  bool is_aedat4() const noexcept;
  /// The IMU samples the file carries (AEDAT4 `imu` stream), converted to SI; empty otherwise.
  std::vector<ImuSample> imu();

private:
  struct State;
  std::unique_ptr<State> state_;
};

/// True when `path` names an AEDAT4 file (by extension).
bool is_aedat4_path(const std::filesystem::path& path);

/// `convert_event_file`'s choices.
struct EventFileConversion {
  std::string compression = "lz4";  ///< AEDAT4 output: none, lz4, lz4-high, zstd, zstd-high
  /// The sensor size: enforced on text input, and declared by AEDAT4 output. Unset: what the
  /// input declares, else the bounding box of its events (a first pass over it).
  std::optional<cv::Size> resolution;
  bool salvage = false;                                              ///< as `EventFileOptions::salvage`
  std::function<void(const std::string& summary)> on_salvaged = {};  ///< as `EventFileOptions::on_salvaged`
};

/// Converts events between AEDAT4, CSV and TXT, by the output's extension (`.aedat4`, `.csv`,
/// `.txt`; any other is a `ConfigError`), streaming in constant memory. AEDAT4 to AEDAT4
/// carries the IMU stream over. Throws `InputError` (bad input, an unwritable output) or
/// `ConfigError` (a bad choice); the output appears only when complete.
void convert_event_file(const std::filesystem::path& in, const std::filesystem::path& out,
                        const EventFileConversion& conversion = {});

}  // namespace evalt
