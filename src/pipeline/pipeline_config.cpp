// The pipeline config: its preparation for a camera, the thread schedule, the YAML file (one
// block per stage, every key optional) and the settings a report records.
#include "evalt/pipeline/pipeline_config.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "evalt/core/error.hpp"
#include "evalt/io/text/yaml_reader.hpp"

namespace evalt {
namespace {

/// Milliseconds in the file, microseconds in the config.
void read_millis(const YamlReader& yaml, std::string_view key, std::int64_t& us) {
  double ms = static_cast<double>(us) / 1000.0;
  yaml.read(key, ms);
  if (!(std::abs(ms) <= 1e9)) yaml.fail(key, "must be a finite number of milliseconds");
  us = static_cast<std::int64_t>(std::llround(ms * 1000.0));
}

/// A count in the file, `std::size_t` in the config.
void read_count(const YamlReader& yaml, std::string_view key, std::size_t& value, const char* unit) {
  if (!yaml.has(key)) return;
  const int v = yaml.required_integer(key);
  if (v < 0) yaml.fail(key, std::string("must be >= 0 (") + unit + ")");
  value = static_cast<std::size_t>(v);
}

/// A name from an enum's table; a bad one is reported with the file and key.
template <class Enum, class Parse>
void read_choice(const YamlReader& yaml, std::string_view key, Enum& value, Parse&& parse) {
  std::string name;
  yaml.read_text(key, name);
  if (name.empty() && !yaml.has(key)) return;
  try {
    value = parse(name);
  } catch (const ConfigError& e) {
    yaml.fail(key, e.what());
  }
}

/// The file's block of each stage, by the name its errors start with ("PyrLK: levels must
/// be 1..8" is `tracker.levels`); the focus of expansion's keys carry a prefix in `altitude`.
constexpr std::pair<std::string_view, std::string_view> stage_blocks[] = {
    {"Slicer", "slicer."},
    {"PIAdaptiveSlicer", "adaptive_slicing."},
    {"EdgeAccumulator", "accumulator."},
    {"EventSampler", "accumulator."},
    {"GradientScoredFast", "features."},
    {"PyrLK", "tracker."},
    {"SparseFlow", "tracker."},
    {"FlowFilter", "flow_filter."},
    {"AltitudeEstimator", "altitude."},
    {"FocusOfExpansion", "altitude.direction_"},
    {"TravelDirectionCalibration", "altitude."},
    {"AltitudeFilter", "altitude_filter."},
    {"SensorSync", "sensors."},
    {"altitude", "altitude."},
};

/// A stage's range error, at the line and column of the key it names when the file has that
/// key (the stage speaks of microseconds where the file gives milliseconds); else for the file.
[[noreturn]] void fail_at_named_key(const YamlReader& yaml, const std::string& message) {
  const std::size_t colon = message.find(": ");
  if (colon != std::string::npos) {
    const std::string_view stage(message.data(), colon);
    const std::string_view rest = std::string_view(message).substr(colon + 2);
    const std::string field(rest.substr(0, rest.find(' ')));
    for (const auto& [name, block] : stage_blocks) {
      if (name != stage) continue;
      std::string key = std::string(block) + field;
      if (key.ends_with("_us")) key.replace(key.size() - 3, 3, "_ms");
      for (const std::string& candidate : {key, key + "_ms"}) {
        if (yaml.has(candidate)) yaml.fail(candidate, std::string(rest.substr(field.size() + 1)));
      }
    }
  }
  yaml.fail(message);
}

/// The largest gyro bias a config may give, rad/s per axis (57 deg/s).
constexpr double max_gyro_bias_rad_s = 1.0;

}  // namespace

PipelineConfig prepared_for(PipelineConfig c, const CameraModel& camera) {
  camera.validate();
  c.accumulator.resolution = camera.resolution;
  c.flow.background = c.accumulator.encoding == EdgeEncoding::polarity ? c.accumulator.neutral : 0;
  c.altitude.tilt_deg = camera.tilt_deg;
  c.altitude.focal_length_sigma = camera.focal_length_sigma;
  c.altitude.tilt_sigma_deg = camera.tilt_sigma_deg;
  c.velocity.calibration.angle_of_attack_deg = c.altitude.angle_of_attack_deg;
  GroundPlaneMotionConfig& plane = c.velocity.ground_plane;
  plane.min_vectors = c.velocity.direction.min_vectors;
  plane.iterations = c.velocity.direction.iterations;
  plane.max_residual_deg = c.velocity.direction.max_residual_deg;
  plane.min_depression_deg = c.altitude.min_depression_deg;
  c.slicer.mode = SliceMode::time_window;
  if (c.adaptive_slicing) c.slicer.window_us = c.adaptive.initial_window_us;
  return c;
}

void set_threads(PipelineConfig& config, int threads) {
  if (threads < 1) throw ConfigError("threads must be >= 1, got " + std::to_string(threads));
  config.threads.accumulate_beside_flow = threads >= 2;
  config.threads.detect_beside_track = threads >= 3;
}

int threads_of(const PipelineConfig& config) noexcept {
  return 1 + (config.threads.accumulate_beside_flow ? 1 : 0) + (config.threads.detect_beside_track ? 1 : 0);
}

int opencv_threads_for(int threads) noexcept { return std::max(1, threads - 1); }

int io_threads_beside(int io_threads, int pipeline_threads, unsigned cores) noexcept {
  if (cores == 0) return std::max(1, io_threads);
  const int left = static_cast<int>(std::min(cores, 1024u)) - std::max(1, pipeline_threads);
  return std::clamp(left + 1, 1, std::max(1, io_threads));
}

namespace {

PipelineConfig pipeline_config_from(const YamlReader& yaml) {
  PipelineConfig c;
  read_millis(yaml, "slicer.window_ms", c.slicer.window_us);

  yaml.read_flag("adaptive_slicing.enabled", c.adaptive_slicing);
  read_choice(yaml, "adaptive_slicing.control", c.adaptive.control, parse_window_control);
  yaml.read("adaptive_slicing.ratio_gain", c.adaptive.ratio_gain);
  yaml.read("adaptive_slicing.max_ratio", c.adaptive.max_ratio);
  yaml.read("adaptive_slicing.min_event_density", c.adaptive.min_event_density);
  read_millis(yaml, "adaptive_slicing.max_sparse_window_ms", c.adaptive.max_sparse_window_us);
  yaml.read("adaptive_slicing.setpoint_px", c.adaptive.setpoint_px);
  yaml.read("adaptive_slicing.kp", c.adaptive.kp);
  yaml.read("adaptive_slicing.ki", c.adaptive.ki);
  yaml.read("adaptive_slicing.threshold", c.adaptive.threshold);
  read_millis(yaml, "adaptive_slicing.step_ms", c.adaptive.step_us);
  read_millis(yaml, "adaptive_slicing.min_window_ms", c.adaptive.min_window_us);
  read_millis(yaml, "adaptive_slicing.max_window_ms", c.adaptive.max_window_us);
  read_millis(yaml, "adaptive_slicing.initial_window_ms", c.adaptive.initial_window_us);

  yaml.read("accumulator.contribution", c.accumulator.contribution);
  read_choice(yaml, "accumulator.encoding", c.accumulator.encoding, parse_edge_encoding);
  yaml.read("accumulator.neutral", c.accumulator.neutral);
  std::string cap;
  yaml.read_text("accumulator.max_events_per_slice", cap);
  if (cap == "auto") {
    c.auto_shedding = true;
  } else {
    read_count(yaml, "accumulator.max_events_per_slice", c.shedding.max_events, "events, or auto");
  }
  yaml.read_flag("accumulator.shed_scale_contribution", c.shedding.scale_contribution);

  yaml.read("features.threshold", c.flow.features.threshold);
  yaml.read_flag("features.nonmax_suppression", c.flow.features.nonmax_suppression);
  yaml.read("features.max_corners", c.flow.features.max_corners);
  yaml.read("features.min_distance_px", c.flow.features.min_distance_px);

  int window = c.flow.tracker.window.width;
  yaml.read("tracker.window", window);
  c.flow.tracker.window = {window, window};
  yaml.read("tracker.levels", c.flow.tracker.levels);
  yaml.read("tracker.max_iterations", c.flow.tracker.max_iterations);
  yaml.read("tracker.epsilon", c.flow.tracker.epsilon);
  yaml.read("tracker.min_eigen_threshold", c.flow.tracker.min_eigen_threshold);
  yaml.read("tracker.end_support_radius_px", c.flow.tracker.end_support_radius_px);
  yaml.read("tracker.binning", c.flow.binning);
  yaml.read_flag("tracker.local_event_times", c.flow.local_event_times);
  yaml.read("tracker.min_local_events", c.flow.min_local_events);
  yaml.read("tracker.event_times_per_pixel", c.flow.event_times_per_pixel);
  yaml.read_flag("tracker.pipelined", c.threads.detect_beside_track);  // the earlier spelling

  yaml.read("flow_filter.max_magnitude_px", c.flow.filter.max_magnitude_px);
  yaml.read("flow_filter.iqr_factor", c.flow.filter.iqr_factor);

  read_choice(yaml, "derotation", c.derotation, parse_derotation_method);

  read_choice(yaml, "altitude.aggregation", c.altitude.aggregation, parse_altitude_aggregation);
  yaml.read("altitude.min_depression_deg", c.altitude.min_depression_deg);
  yaml.read("altitude.min_event_density", c.min_event_density);
  yaml.read("altitude.min_angle_from_velocity_deg", c.altitude.min_angle_from_velocity_deg);
  yaml.read("altitude.min_features", c.altitude.min_features);
  yaml.read_flag("altitude.project_flow", c.altitude.project_flow);
  yaml.read("altitude.min_feature_flow_px", c.altitude.min_feature_flow_px);
  yaml.read("altitude.known_direction_sigma_deg", c.altitude.known_direction_sigma_deg);
  yaml.read("altitude.max_flow_angle_deg", c.altitude.max_flow_angle_deg);
  yaml.read("altitude.max_cross_flow_px", c.altitude.max_cross_flow_px);
  yaml.read("altitude.max_altitude_m", c.altitude.max_altitude_m);
  yaml.read_flag("altitude.use_groundspeed", c.use_groundspeed);
  yaml.read("altitude.angle_of_attack_deg", c.altitude.angle_of_attack_deg);
  yaml.read("altitude.speed_sigma_mps", c.altitude.speed_sigma_mps);
  yaml.read("altitude.min_relative_sigma", c.altitude.min_relative_sigma);
  yaml.read("altitude.attitude_sigma_deg", c.altitude.attitude_sigma_deg);
  yaml.read("altitude.gyro_bias_sigma_deg_s", c.altitude.gyro_bias_sigma_deg_s);
  yaml.read("altitude.flow_scale_sigma_per_px", c.altitude.flow_scale_sigma_per_px);
  yaml.read("altitude.flow_scale_exact_px", c.altitude.flow_scale_exact_px);
  yaml.read("altitude.sparse_flow_sigma", c.altitude.sparse_flow_sigma);
  yaml.read("altitude.sparse_density", c.altitude.sparse_density);
  yaml.read("altitude.short_flow_sigma", c.altitude.short_flow_sigma);
  yaml.read("altitude.short_flow_px", c.altitude.short_flow_px);
  read_choice(yaml, "altitude.velocity_source", c.velocity.source, parse_velocity_source_choice);
  yaml.read("altitude.ground_velocity_sigma_mps", c.velocity.ground_velocity_sigma_mps);
  yaml.read("altitude.direction_shared_sigma_deg", c.velocity.direction_shared_sigma_deg);
  yaml.read("altitude.max_direction_sigma_deg", c.velocity.max_direction_sigma_deg);
  yaml.read("altitude.direction_sigma_scale", c.velocity.direction_sigma_scale);
  yaml.read("altitude.direction_min_flow_px", c.velocity.direction_min_flow_px);
  yaml.read("altitude.direction_max_roll_deg", c.velocity.direction_max_roll_deg);
  yaml.read("altitude.own_direction_sigma_deg", c.velocity.own_direction_sigma_deg);
  yaml.read_flag("altitude.fuse_flow_direction", c.velocity.fuse_flow_direction);
  yaml.read("altitude.angle_of_attack_sigma_deg", c.velocity.calibration.angle_of_attack_sigma_deg);
  yaml.read("altitude.sideslip_sigma_deg", c.velocity.calibration.sideslip_sigma_deg);
  yaml.read("altitude.direction_drift_deg_per_sqrt_s", c.velocity.calibration.drift_deg_per_sqrt_s);
  yaml.read("altitude.direction_gate_sigma", c.velocity.calibration.gate_sigma);
  read_choice(yaml, "altitude.direction_fit", c.velocity.direction_fit, parse_direction_fit);
  yaml.read("altitude.direction_min_vectors", c.velocity.direction.min_vectors);
  yaml.read("altitude.direction_max_residual_deg", c.velocity.direction.max_residual_deg);

  // A missing key keeps the default, whatever the default is.
  read_choice(yaml, "altitude_filter.mode", c.filter.mode, parse_altitude_filter_mode);
  yaml.read("altitude_filter.gain_per_s", c.filter.gain_per_s);
  yaml.read("altitude_filter.acceleration_noise", c.filter.acceleration_noise);
  yaml.read("altitude_filter.relative_noise", c.filter.relative_noise);
  yaml.read("altitude_filter.max_hold_ms", c.filter.max_hold_ms);
  yaml.read("altitude_filter.gate_sigma", c.filter.gate_sigma);
  yaml.read("altitude_filter.huber_sigma", c.filter.huber_sigma);
  yaml.read("altitude_filter.max_rejections", c.filter.max_rejections);
  yaml.read("altitude_filter.agreement_sigma", c.filter.agreement_sigma);
  yaml.read("altitude_filter.max_flight_path_deg", c.filter.max_flight_path_deg);
  yaml.read("altitude_filter.shared_relative_sigma", c.filter.shared_relative_sigma);
  yaml.read("altitude_filter.consistency_window", c.filter.consistency_window);
  yaml.read("altitude_filter.consistency_lags", c.filter.consistency_lags);
  yaml.read("altitude_filter.max_sigma_inflation", c.filter.max_sigma_inflation);
  yaml.read("altitude_filter.startup_sigma_inflation", c.filter.startup_sigma_inflation);
  yaml.read_flag("altitude_filter.use_vertical_rate", c.filter.use_vertical_rate);
  yaml.read("altitude_filter.terrain_slope_sigma", c.filter.terrain_slope_sigma);

  read_millis(yaml, "sensors.max_lag_ms", c.sensors.max_lag_us);
  read_millis(yaml, "sensors.max_telemetry_gap_ms", c.sensors.max_telemetry_gap_us);
  read_millis(yaml, "sensors.telemetry_hold_ms", c.sensors.telemetry_hold_us);
  read_millis(yaml, "sensors.keep_history_ms", c.sensors.keep_history_us);
  read_count(yaml, "sensors.forget_above_samples", c.sensors.forget_above_samples, "samples");

  yaml.read_flag("threads.accumulate_beside_flow", c.threads.accumulate_beside_flow);
  yaml.read_flag("threads.detect_beside_track", c.threads.detect_beside_track);
  read_count(yaml, "threads.split_accumulation_from", c.threads.split_accumulation_from, "events");

  yaml.read_flag("gyro_bias_estimation.enabled", c.gyro_bias_estimation.enabled);
  read_millis(yaml, "gyro_bias_estimation.span_ms", c.gyro_bias_estimation.span_us);
  yaml.read("gyro_bias_estimation.attitude_sigma_deg", c.gyro_bias_estimation.attitude_sigma_deg);
  yaml.read("gyro_bias_estimation.prior_sigma_deg_s", c.gyro_bias_estimation.prior_sigma_deg_s);
  yaml.read("gyro_bias_estimation.rotation_sigma", c.gyro_bias_estimation.rotation_sigma);
  if (const auto bias = yaml.read_numbers("gyro_bias", 3, "rad/s")) {
    for (int i = 0; i < 3; ++i) c.gyro_bias[i] = (*bias)[static_cast<std::size_t>(i)];
    // A bias is the gyro's error at rest: a MEMS gyro's is a few deg/s at most, and one of a
    // whole radian per second would leave no rate to measure (degrees given as radians).
    for (const double b : *bias) {
      if (!(std::abs(b) <= max_gyro_bias_rad_s)) {
        yaml.fail("gyro_bias", "must hold three rates of at most " + number_text(max_gyro_bias_rad_s) +
                                   " rad/s each, got " + number_text(b));
      }
    }
  }
  yaml.reject_unknown_keys();
  // Let every stage check its own ranges now, with the file's name on the message, and the
  // line and column of the key the message names.
  try {
    const Slicer check_slicer(c.slicer);
    const PIAdaptiveSlicer check_adaptive(c.adaptive);
    const GyroBiasEstimator check_gyro_bias(c.gyro_bias_estimation);
    const EdgeAccumulator check_accumulator(c.accumulator);
    const EventSampler check_sampler(c.shedding);
    const SparseFlow check_flow(c.flow);
    const AltitudeEstimator check_estimator(c.altitude);
    const AltitudeFilter check_filter(c.filter);
    const FocusOfExpansion check_direction(c.velocity.direction);
    TravelDirectionCalibrationConfig calibration = c.velocity.calibration;
    calibration.angle_of_attack_deg = c.altitude.angle_of_attack_deg;
    const TravelDirectionCalibration check_calibration(calibration);
    // The velocity's keys have no stage of their own to check them.
    const auto within = [](const char* key, double value, double lo, double hi) {
      if (!(value >= lo && value <= hi)) {
        throw ConfigError(std::string("altitude: ") + key + " must be " + number_text(lo) + ".." + number_text(hi) +
                          ", got " + number_text(value));
      }
    };
    const VelocityConfig& v = c.velocity;
    within("min_event_density", c.min_event_density, 0, 1000);
    within("own_direction_sigma_deg", v.own_direction_sigma_deg, 0, 90);
    within("direction_max_roll_deg", v.direction_max_roll_deg, 0, 180);
    within("direction_min_flow_px", v.direction_min_flow_px, 0, 1000);
    within("direction_sigma_scale", v.direction_sigma_scale, 1, 100);
    within("ground_velocity_sigma_mps", v.ground_velocity_sigma_mps, 0, 100);
    within("direction_shared_sigma_deg", v.direction_shared_sigma_deg, 0, 90);
    within("max_direction_sigma_deg", v.max_direction_sigma_deg, 0, 90);
    const SensorSync check_sensors(c.sensors, {});
  } catch (const ConfigError& e) {
    fail_at_named_key(yaml, e.what());
  }
  return c;
}

}  // namespace

PipelineConfig read_pipeline_config(const std::filesystem::path& path) {
  return pipeline_config_from(YamlReader(path, "config"));
}

PipelineConfig read_pipeline_config_text(std::string_view yaml, const std::string& name) {
  return pipeline_config_from(YamlReader::from_text(yaml, name, "config"));
}

bool sheds(const PipelineConfig& config) noexcept { return config.auto_shedding || config.shedding.max_events > 0; }

std::string settings_json(const PipelineConfig& c) {
  nlohmann::ordered_json j;
  j["adaptive_slicing"] = c.adaptive_slicing;
  j["window_ms"] = static_cast<double>(c.slicer.window_us) * 1e-3;
  j["derotation"] = std::string(to_string(c.derotation));
  j["aggregation"] = std::string(to_string(c.altitude.aggregation));
  j["filter"] = std::string(to_string(c.filter.mode));
  j["filter_vertical_rate"] = c.filter.use_vertical_rate;
  j["velocity_source"] = std::string(to_string(c.velocity.source));
  j["direction_fit"] = std::string(to_string(c.velocity.direction_fit));
  j["fuse_flow_direction"] = c.velocity.fuse_flow_direction;
  j["lk_window"] = c.flow.tracker.window.width;
  j["lk_levels"] = c.flow.tracker.levels;
  j["binning"] = c.flow.binning;
  j["local_event_times"] = c.flow.local_event_times;
  j["min_local_events"] = c.flow.min_local_events;
  j["event_times_per_pixel"] = c.flow.event_times_per_pixel;
  j["accumulate_beside_flow"] = c.threads.accumulate_beside_flow;
  j["detect_beside_track"] = c.threads.detect_beside_track;
  j["threads"] = threads_of(c);
  if (c.auto_shedding) {
    j["max_events_per_slice"] = "auto";
  } else {
    j["max_events_per_slice"] = c.shedding.max_events;
  }
  j["shed_scale_contribution"] = c.shedding.scale_contribution;
  j["gyro_bias_estimation"] = c.gyro_bias_estimation.enabled;
  return j.dump();
}

}  // namespace evalt
