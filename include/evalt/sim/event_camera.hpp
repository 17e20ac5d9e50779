#pragma once
/// @file
/// The DVS pixel model of the simulator: log-intensity change detection with per-pixel
/// thresholds, refractory period, photoreceptor bandwidth, background activity and the
/// DVXplorer's frame-synchronous readout.

#include <cstdint>
#include <functional>
#include <string_view>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "evalt/core/event.hpp"

namespace evalt::sim {

/// The DVXplorer's sensitivity presets and our contrast thresholds for them. The thesis
/// (table 5.1) lists the bias register values 15, 12, 9, 5, 2 for very-low .. very-high; we map
/// a register value r to the log-intensity contrast threshold C = 0.03 r (0.45 .. 0.06): a
/// linear reading of the register, since the chip's own curve is not published.
enum class Sensitivity { very_low, low, medium, high, very_high };

Sensitivity parse_sensitivity(std::string_view name);
std::string_view to_string(Sensitivity s) noexcept;
/// The contrast threshold of a preset (log units).
double contrast_threshold(Sensitivity s) noexcept;

/// EventCamera's parameters.
struct EventCameraConfig {
  double contrast_on = 0.27;         ///< ON threshold, log units, > 0
  double contrast_off = 0.27;        ///< OFF threshold, log units, > 0
  double threshold_mismatch = 0.03;  ///< per-pixel threshold spread, standard deviation as a fraction, >= 0
  std::int64_t refractory_us = 100;  ///< a pixel is blind this long after an event, >= 0
  /// Photoreceptor cut-off frequency at `lux`, Hz; it scales with the illumination, so low light
  /// smears fast changes (0 disables the low-pass).
  double cutoff_hz_at_1000_lux = 2000;
  double lux = 1000;  ///< scene illumination, > 0
  /// Background activity per pixel at 1000 lux, Hz; it grows as 1000 / lux in dimmer light.
  double noise_rate_hz = 0.05;
  /// Readout frames per second (EFPS): timestamps are quantised up to the next readout, and a
  /// pixel fires at most once per polarity and readout. 0 keeps continuous timestamps.
  int efps = 1000;
  /// false: `reset` puts every reference at the first image's level, a sensor switched on at
  /// that image. true: each pixel starts at a random point between two of its events (its level
  /// minus a draw uniform in (-contrast_off, contrast_on)), as a sensor that has been watching a
  /// moving scene: its references hold levels of scenes long gone, not of the image below it.
  bool settled_start = false;
  std::uint64_t seed = 1;
};

/// Converts a sequence of log-intensity images into events.
///
/// Between two images the log intensity of each pixel is taken as linear in time;
/// each crossing of the pixel's reference level plus or minus its threshold is an event at the
/// interpolated crossing time, so a large change produces several events in one step, and the
/// reference moves by one threshold per event. A crossing during the refractory period is lost
/// (the reference still moves, as the pixel's reset would). The renderer must step so that the
/// image moves by well under a pixel between images.
class EventCamera {
public:
  using Config = EventCameraConfig;

  /// Validates the config; throws `ConfigError`.
  EventCamera(cv::Size resolution, Config config);

  /// Starts from `log_image` (CV_32F) at `t_us`: every reference equals the current level, or
  /// with `settled_start` lies within a threshold of it.
  void reset(const cv::Mat& log_image, std::int64_t t_us);
  /// Advances to `log_image` at `t_us` (> previous) and appends the step's events to `out` in
  /// time order (ties by row, column, polarity: deterministic for any thread count).
  void step(const cv::Mat& log_image, std::int64_t t_us, EventBuffer& out);

  /// The rows one pass of `step` reads together; a chunk's events are made on one thread. Small:
  /// a chunk is made and seen at once (4 rendered rows of 320 columns take about 30 us), so
  /// threads that run out of chunks wait on the last ones for little (16 rows lost 0.1 s of a
  /// 3 s flight that way on 2 threads).
  static constexpr int chunk_rows = 4;
  /// Writes rows `rows` of the image a step is about to read; called once per chunk, from any
  /// thread, never for one row twice.
  using RowFill = std::function<void(cv::Range rows)>;
  /// As `step`, with `log_image` (allocated, CV_32F) made by `fill` chunk by chunk, each chunk just
  /// before it is read: the image is made and seen in one parallel pass, while its rows are in the
  /// cache. The events do not depend on the thread count.
  void step(const cv::Mat& log_image, std::int64_t t_us, EventBuffer& out, const RowFill& fill);

  std::int64_t time_us() const noexcept { return t_us_; }

private:
  bool emit(std::size_t pixel, std::int64_t t, bool on, Event& e);
  /// The crossings of rows `rows` (the pass's chunk `chunk`) in a step from `t0`, `dt_us` long,
  /// into chunks_[chunk].
  void cross_rows(const cv::Mat& log_image, cv::Range rows, std::int64_t t0, double dt_us, float follow, int chunk);

  cv::Size size_;
  Config config_;
  double readout_us_ = 0;
  std::vector<float> reference_, level_;  // per pixel: reference, (filtered) current level
  std::vector<float> previous_;           // the level before the step
  std::vector<float> threshold_on_, threshold_off_;
  /// When a pixel may fire again, and the readout slot of its last event per polarity: read
  /// only where a pixel crosses, so kept together in one cache line's reach.
  struct Firing {
    std::int64_t refractory_until, last_slot_on, last_slot_off;
  };
  std::vector<Firing> firing_;
  /// Orders out[first..] (the crossings up to `noise`, then the noise events) by time, row,
  /// column and polarity.
  void order(EventBuffer& out, std::size_t first, std::size_t noise);

  std::vector<EventBuffer> chunks_;
  EventBuffer ordered_;                      // a step's events, ordered
  std::vector<std::size_t> at_time_;         // the counting sort's offsets per microsecond
  std::vector<std::vector<int>> crossings_;  // per chunk: the columns of a row that crossed
  std::int64_t t_us_ = 0;
  std::uint64_t step_index_ = 0;
};

}  // namespace evalt::sim
