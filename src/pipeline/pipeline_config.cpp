// Reading the pipeline config YAML: one block per stage, every key optional.
#include <string>

#include <opencv2/core.hpp>

#include "evalt/core/error.hpp"
#include "io/yaml_file.hpp"
#include "evalt/pipeline/pipeline.hpp"

namespace evalt {
namespace {

class ConfigReader {
public:
  ConfigReader(std::string file, cv::FileNode root) : file_(std::move(file)), root_(root) {}

  cv::FileNode block(const char* name) const { return root_[name]; }

  template <class T>
  void number(const cv::FileNode& block, const char* block_name, const char* key, T& value) const {
    if (block.empty() || block.isNone()) return;
    const cv::FileNode n = block[key];
    if (n.empty() || n.isNone()) return;
    if (!n.isInt() && !n.isReal()) fail(block_name, key, "must be a number");
    value = static_cast<T>(static_cast<double>(n));
  }

  void flag(const cv::FileNode& block, const char* block_name, const char* key, bool& value) const {
    if (block.empty() || block.isNone()) return;
    const cv::FileNode n = block[key];
    if (n.empty() || n.isNone()) return;
    if (!n.isInt()) fail(block_name, key, "must be 0 or 1");
    value = static_cast<int>(n) != 0;
  }

  std::string text(const cv::FileNode& block, const char* block_name, const char* key, std::string value) const {
    const cv::FileNode n = key ? (block.empty() ? block : block[key]) : block;
    if (n.empty() || n.isNone()) return value;
    if (!n.isString()) fail(block_name, key ? key : "", "must be a string");
    return static_cast<std::string>(n);
  }

  /// Milliseconds in the file, microseconds in the config.
  void millis(const cv::FileNode& block, const char* block_name, const char* key, std::int64_t& us) const {
    double ms = static_cast<double>(us) / 1000.0;
    number(block, block_name, key, ms);
    us = static_cast<std::int64_t>(std::llround(ms * 1000.0));
  }

  [[noreturn]] void fail(const char* block, const char* key, const std::string& what) const {
    throw InputError(file_, std::string("key '") + block + (key[0] ? "." : "") + key + "' " + what);
  }

  template <class Parse>
  auto parse(const char* block, const char* key, const std::string& value, Parse&& p) const {
    try {
      return p(value);
    } catch (const ConfigError& e) {
      fail(block, key, e.what());
    }
  }

private:
  std::string file_;
  cv::FileNode root_;
};

}  // namespace

PipelineConfig read_pipeline_config(const std::filesystem::path& path) {
  const std::string name = path.string();
  cv::FileStorage fs = io_detail::open_yaml(path, "config");
  PipelineConfig c;
  const ConfigReader r(name, fs.root());
  try {
    const cv::FileNode s = r.block("slicer");
    r.millis(s, "slicer", "window_ms", c.slicer.window_us);

    const cv::FileNode a = r.block("adaptive_slicing");
    r.flag(a, "adaptive_slicing", "enabled", c.adaptive_slicing);
    r.number(a, "adaptive_slicing", "setpoint_px", c.adaptive.setpoint_px);
    r.number(a, "adaptive_slicing", "kp", c.adaptive.kp);
    r.number(a, "adaptive_slicing", "ki", c.adaptive.ki);
    r.number(a, "adaptive_slicing", "threshold", c.adaptive.threshold);
    r.millis(a, "adaptive_slicing", "step_ms", c.adaptive.step_us);
    r.millis(a, "adaptive_slicing", "min_window_ms", c.adaptive.min_window_us);
    r.millis(a, "adaptive_slicing", "max_window_ms", c.adaptive.max_window_us);
    r.millis(a, "adaptive_slicing", "initial_window_ms", c.adaptive.initial_window_us);

    const cv::FileNode acc = r.block("accumulator");
    r.number(acc, "accumulator", "contribution", c.accumulator.contribution);
    const std::string encoding =
        r.text(acc, "accumulator", "encoding", c.accumulator.encoding == EdgeEncoding::count ? "count" : "polarity");
    if (encoding != "count" && encoding != "polarity") r.fail("accumulator", "encoding", "must be count or polarity");
    c.accumulator.encoding = encoding == "count" ? EdgeEncoding::count : EdgeEncoding::polarity;
    r.number(acc, "accumulator", "neutral", c.accumulator.neutral);

    const cv::FileNode f = r.block("features");
    r.number(f, "features", "threshold", c.flow.features.threshold);
    r.flag(f, "features", "nonmax_suppression", c.flow.features.nonmax_suppression);
    r.number(f, "features", "max_corners", c.flow.features.max_corners);
    r.number(f, "features", "min_distance_px", c.flow.features.min_distance_px);

    const cv::FileNode t = r.block("tracker");
    int window = c.flow.tracker.window.width;
    r.number(t, "tracker", "window", window);
    c.flow.tracker.window = {window, window};
    r.number(t, "tracker", "levels", c.flow.tracker.levels);
    r.number(t, "tracker", "max_iterations", c.flow.tracker.max_iterations);
    r.number(t, "tracker", "epsilon", c.flow.tracker.epsilon);
    r.number(t, "tracker", "min_eigen_threshold", c.flow.tracker.min_eigen_threshold);
    r.number(t, "tracker", "end_support_radius_px", c.flow.tracker.end_support_radius_px);
    r.flag(t, "tracker", "pipelined", c.flow.pipelined);

    const cv::FileNode ff = r.block("flow_filter");
    r.number(ff, "flow_filter", "max_magnitude_px", c.flow.filter.max_magnitude_px);
    r.number(ff, "flow_filter", "iqr_factor", c.flow.filter.iqr_factor);

    const std::string derotation = r.text(fs["derotation"], "derotation", nullptr, std::string(to_string(c.derotation)));
    c.derotation = r.parse("derotation", "", derotation, parse_derotation_method);

    const cv::FileNode al = r.block("altitude");
    c.altitude.aggregation =
        r.parse("altitude", "aggregation", r.text(al, "altitude", "aggregation", std::string(to_string(c.altitude.aggregation))),
                parse_altitude_aggregation);
    r.number(al, "altitude", "min_depression_deg", c.altitude.min_depression_deg);
    r.number(al, "altitude", "min_angle_from_velocity_deg", c.altitude.min_angle_from_velocity_deg);
    r.number(al, "altitude", "min_features", c.altitude.min_features);
    r.number(al, "altitude", "max_altitude_m", c.altitude.max_altitude_m);
    r.flag(al, "altitude", "use_groundspeed", c.use_groundspeed);
    r.number(al, "altitude", "angle_of_attack_deg", c.altitude.angle_of_attack_deg);

    const cv::FileNode lf = r.block("altitude_filter");
    // A missing key keeps the default, whatever the default is.
    c.filter.mode = r.parse("altitude_filter", "mode",
                            r.text(lf, "altitude_filter", "mode", std::string(to_string(c.filter.mode))),
                            parse_altitude_filter_mode);
    r.number(lf, "altitude_filter", "gain_per_s", c.filter.gain_per_s);
    r.number(lf, "altitude_filter", "acceleration_noise", c.filter.acceleration_noise);
    r.number(lf, "altitude_filter", "relative_noise", c.filter.relative_noise);

    const cv::FileNode th = r.block("threads");
    r.flag(th, "threads", "accumulate_beside_flow", c.accumulate_beside_flow);
    double split = static_cast<double>(c.split_accumulation_from);
    r.number(th, "threads", "split_accumulation_from", split);
    if (!(split >= 0 && split <= 1e12)) r.fail("threads", "split_accumulation_from", "must be >= 0 (events)");
    c.split_accumulation_from = static_cast<std::size_t>(split);

    const cv::FileNode bias = fs["gyro_bias"];
    if (!bias.empty() && !bias.isNone()) {
      if (!bias.isSeq() || bias.size() != 3) r.fail("gyro_bias", "", "must be a sequence of 3 numbers (rad/s)");
      for (int i = 0; i < 3; ++i) c.gyro_bias[i] = static_cast<double>(bias[i]);
    }
  } catch (const cv::Exception& e) {
    throw InputError(name, "malformed value: " + std::string(e.err));
  }
  // Let every stage check its own ranges now, with the file's name on the message.
  try {
    const Slicer check_slicer(c.slicer);
    const PIAdaptiveSlicer check_adaptive(c.adaptive);
    const EdgeAccumulator check_accumulator(c.accumulator);
    const SparseFlow check_flow(SparseFlowConfig{c.flow.features, c.flow.tracker, c.flow.filter, false});
    const AltitudeEstimator check_estimator(c.altitude);
    const AltitudeFilter check_filter(c.filter);
  } catch (const ConfigError& e) {
    throw InputError(name, e.what());
  }
  return c;
}

}  // namespace evalt
