#pragma once
/// @file
/// A summary of an event file, as `evalt info` prints it.

#include <cstdint>
#include <filesystem>
#include <string>

#include <opencv2/core/types.hpp>

namespace evalt {

struct EventFileInfo {
  std::string format;          ///< "csv" (t,x,y,p in us) or "txt" (t x y p in seconds)
  std::string compression;     ///< "none" for text files
  cv::Size resolution{0, 0};   ///< declared by the file, else the bounding box of the events seen
  bool resolution_declared = false;
  std::int64_t event_count = 0;
  std::int64_t on_count = 0;   ///< events of polarity ON
  std::int64_t first_t = 0;    ///< microseconds; meaningful only when event_count > 0
  std::int64_t last_t = 0;     ///< microseconds

  /// last_t - first_t, seconds.
  double duration_s() const noexcept { return event_count > 0 ? double(last_t - first_t) * 1e-6 : 0.0; }
  /// Mean rate, million events per second; 0 when the duration is 0.
  double mean_meps() const noexcept {
    const double d = duration_s();
    return d > 0 ? double(event_count) / d * 1e-6 : 0.0;
  }
};

/// Reads the whole file once (streaming, constant memory). Throws `InputError` on bad input.
EventFileInfo describe_event_file(const std::filesystem::path& path);

}  // namespace evalt
