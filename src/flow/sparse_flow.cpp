#include "evalt/flow/sparse_flow.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "evalt/core/error.hpp"
#include "evalt/core/stopwatch.hpp"

namespace evalt {

namespace {

void check_binning(int factor) {
  if (factor != 1 && factor != 2)
    throw ConfigError("SparseFlow: binning must be 1 or 2, got " + std::to_string(factor));
}

}  // namespace

void bin_edge_image(const cv::Mat& image, cv::Mat& binned, int background) {
  if (image.type() != CV_8UC1) {
    throw ConfigError("bin_edge_image: the edge image must be CV_8UC1, got type " + std::to_string(image.type()));
  }
  binned.create(image.rows / 2, image.cols / 2, CV_8UC1);
  const int b = std::clamp(background, 0, 255);
  for (int y = 0; y < binned.rows; ++y) {
    const std::uint8_t* r0 = image.ptr<std::uint8_t>(2 * y);
    const std::uint8_t* r1 = image.ptr<std::uint8_t>(2 * y + 1);
    std::uint8_t* out = binned.ptr<std::uint8_t>(y);
    for (int x = 0; x < binned.cols; ++x) {
      const int sum = r0[2 * x] + r0[2 * x + 1] + r1[2 * x] + r1[2 * x + 1] - 3 * b;
      out[x] = static_cast<std::uint8_t>(std::clamp(sum, 0, 255));
    }
  }
}

void rescale_to_mid_times(FlowField& flow, const EventTimeImage& from, const EventTimeImage& to, int radius,
                          int min_events) {
  const double interval = static_cast<double>(flow.t_to - flow.t_from);
  if (!(interval > 0)) return;
  for (FlowVector& v : flow.vectors) {
    if (!v.tracked) continue;
    const std::optional<double> seen_from = from.mean_time_us(v.start, radius, min_events);
    const std::optional<double> seen_to = to.mean_time_us(v.end, radius, min_events);
    if (!seen_from || !seen_to) continue;
    const double spanned = *seen_to - *seen_from;
    if (!(spanned > 0.3 * interval)) continue;
    const auto scale = static_cast<float>(std::clamp(interval / spanned, 0.5, 2.0));
    const cv::Point2f end = v.start + scale * (v.end - v.start);
    // A tracked end lies inside the image: one scaled out of it stays as tracked.
    if (end.x >= 0 && end.y >= 0 && end.x < static_cast<float>(to.size().width) &&
        end.y < static_cast<float>(to.size().height))
      v.end = end;
  }
}

SparseFlow::SparseFlow(Config config)
    : config_(config),
      detector_(config.features),
      tracker_(config.tracker),
      filter_(config.filter),
      binning_(config.binning) {
  check_binning(config_.binning);
  if (config_.background < 0 || config_.background > 255) {
    throw ConfigError("SparseFlow: background must be 0..255, got " + std::to_string(config_.background));
  }
  if (config_.min_local_events < 1) {
    throw ConfigError("SparseFlow: min_local_events must be at least 1, got " +
                      std::to_string(config_.min_local_events));
  }
  if (!(config_.event_times_per_pixel >= 0 && config_.event_times_per_pixel <= 1e6)) {
    throw ConfigError("SparseFlow: event_times_per_pixel must be 0..1000000, got " +
                      number_text(config_.event_times_per_pixel));
  }
}

void SparseFlow::set_binning(int factor) {
  check_binning(factor);
  if (factor != binning_) has_previous_ = false;
  binning_ = factor;
}

bool SparseFlow::process(const cv::Mat& edge_image, std::int64_t t_mid, FlowField& flow,
                         std::vector<std::uint32_t>& kept, JobRunner* runner, EventTimeImage* event_times) {
  const Stopwatch total;
  timing_ = {};
  flow.clear();
  kept.clear();

  const cv::Mat* image = &edge_image;
  if (binning_ == 2) {
    const Stopwatch watch;
    bin_edge_image(edge_image, binned_, config_.background);
    timing_.pyramid_ms = watch.ms();  // the binning is part of the images' preparation
    image = &binned_;
  }
  const bool have_pair = has_previous_ && !previous_corners_.empty();
  // The two jobs share nothing mutable: detection writes only current_corners_ and its time.
  const auto detect = [&] {
    const Stopwatch watch;
    detector_.detect(*image, current_corners_);
    timing_.detect_ms = watch.ms();
  };
  const auto track = [&] {
    Stopwatch watch;
    tracker_.build_pyramid(*image, current_pyramid_);
    timing_.pyramid_ms += watch.restart();
    if (!have_pair) return;
    tracker_.track(previous_pyramid_, current_pyramid_, previous_corners_, flow);
    if (binning_ == 2) {
      // A binned pixel's centre lies between the four sensor pixels it holds.
      const auto sensor = [](cv::Point2f p) { return cv::Point2f(2 * p.x + 0.5f, 2 * p.y + 0.5f); };
      for (FlowVector& v : flow.vectors) {
        v.start = sensor(v.start);
        v.end = sensor(v.end);
      }
    }
    flow.t_from = previous_t_;
    flow.t_to = t_mid;
    if (config_.local_event_times && event_times != nullptr && !event_times->empty() && !previous_times_.empty()) {
      // LK's window about each end (a radius of half its width): the patch the tracker
      // matched, in the sensor's pixels.
      rescale_to_mid_times(flow, previous_times_, *event_times, config_.tracker.window.width / 2 * binning_,
                           config_.min_local_events);
    }
    timing_.track_ms = watch.restart();
    filter_.select(flow, kept);
    timing_.filter_ms = watch.ms();
  };
  if (runner != nullptr) {
    runner->run_both(detect, track);
  } else {
    track();
    detect();
  }

  std::swap(previous_pyramid_, current_pyramid_);
  std::swap(previous_corners_, current_corners_);
  if (event_times != nullptr && config_.local_event_times) {
    std::swap(previous_times_, *event_times);
  } else {
    previous_times_ = {};  // the next pair must not take another slice's for this one's
  }
  previous_t_ = t_mid;
  has_previous_ = true;
  timing_.total_ms = total.ms();
  return have_pair;
}

}  // namespace evalt
