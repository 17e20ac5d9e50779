#include "evalt/pipeline/pipeline_config.hpp"

#include <gtest/gtest.h>

#include <string>
#include <utility>

#include "evalt/core/error.hpp"
#include "test_util.hpp"

namespace evalt {
namespace {

TEST(PipelineConfig, TheQuadrotorConfigChangesOnlyTheOutputFiltersMotion) {
  const PipelineConfig q = read_pipeline_config(std::filesystem::path(EVALT_DATA_DIR) / "quadrotor.yaml"), d;
  EXPECT_EQ(q.filter.acceleration_noise, 5.0);
  EXPECT_EQ(q.filter.max_flight_path_deg, 90);
  EXPECT_EQ(q.filter.mode, d.filter.mode);
  EXPECT_EQ(q.altitude.tilt_deg, d.altitude.tilt_deg);
  EXPECT_EQ(q.slicer.window_us, d.slicer.window_us);
}

TEST(PipelineConfig, TheShippedConfigIsTheDefaults) {
  const auto path = std::filesystem::path(EVALT_DATA_DIR) / "config.yaml";
  const PipelineConfig c = read_pipeline_config(path), d;
  // Every field the file can set.
  EXPECT_EQ(c.slicer.window_us, d.slicer.window_us);
  EXPECT_EQ(c.adaptive_slicing, d.adaptive_slicing);
  EXPECT_EQ(c.shedding.max_events, d.shedding.max_events);
  EXPECT_EQ(c.shedding.scale_contribution, d.shedding.scale_contribution);
  EXPECT_EQ(c.auto_shedding, d.auto_shedding);
  EXPECT_EQ(c.adaptive.setpoint_px, d.adaptive.setpoint_px);
  EXPECT_EQ(c.adaptive.kp, d.adaptive.kp);
  EXPECT_EQ(c.adaptive.ki, d.adaptive.ki);
  EXPECT_EQ(c.adaptive.threshold, d.adaptive.threshold);
  EXPECT_EQ(c.adaptive.step_us, d.adaptive.step_us);
  EXPECT_EQ(c.adaptive.min_window_us, d.adaptive.min_window_us);
  EXPECT_EQ(c.adaptive.max_window_us, d.adaptive.max_window_us);
  EXPECT_EQ(c.adaptive.initial_window_us, d.adaptive.initial_window_us);
  EXPECT_EQ(c.accumulator.contribution, d.accumulator.contribution);
  EXPECT_EQ(c.accumulator.encoding, d.accumulator.encoding);
  EXPECT_EQ(c.accumulator.neutral, d.accumulator.neutral);
  EXPECT_EQ(c.flow.features.threshold, d.flow.features.threshold);
  EXPECT_EQ(c.flow.features.nonmax_suppression, d.flow.features.nonmax_suppression);
  EXPECT_EQ(c.flow.features.max_corners, d.flow.features.max_corners);
  EXPECT_EQ(c.flow.features.min_distance_px, d.flow.features.min_distance_px);
  EXPECT_EQ(c.flow.tracker.window, d.flow.tracker.window);
  EXPECT_EQ(c.flow.tracker.levels, d.flow.tracker.levels);
  EXPECT_EQ(c.flow.tracker.max_iterations, d.flow.tracker.max_iterations);
  EXPECT_EQ(c.flow.tracker.epsilon, d.flow.tracker.epsilon);
  EXPECT_EQ(c.flow.tracker.min_eigen_threshold, d.flow.tracker.min_eigen_threshold);
  EXPECT_EQ(c.flow.tracker.end_support_radius_px, d.flow.tracker.end_support_radius_px);
  EXPECT_EQ(c.flow.binning, d.flow.binning);
  EXPECT_EQ(c.flow.local_event_times, d.flow.local_event_times);
  EXPECT_EQ(c.flow.min_local_events, d.flow.min_local_events);
  EXPECT_EQ(c.flow.event_times_per_pixel, d.flow.event_times_per_pixel);
  EXPECT_EQ(c.flow.filter.max_magnitude_px, d.flow.filter.max_magnitude_px);
  EXPECT_EQ(c.flow.filter.iqr_factor, d.flow.filter.iqr_factor);
  EXPECT_EQ(c.derotation, d.derotation);
  EXPECT_EQ(c.altitude.aggregation, d.altitude.aggregation);
  EXPECT_EQ(c.altitude.min_depression_deg, d.altitude.min_depression_deg);
  EXPECT_EQ(c.altitude.min_angle_from_velocity_deg, d.altitude.min_angle_from_velocity_deg);
  EXPECT_EQ(c.altitude.min_features, d.altitude.min_features);
  EXPECT_EQ(c.altitude.known_direction_sigma_deg, d.altitude.known_direction_sigma_deg);
  EXPECT_EQ(c.altitude.max_flow_angle_deg, d.altitude.max_flow_angle_deg);
  EXPECT_EQ(c.altitude.max_cross_flow_px, d.altitude.max_cross_flow_px);
  EXPECT_EQ(c.altitude.project_flow, d.altitude.project_flow);
  EXPECT_EQ(c.altitude.min_feature_flow_px, d.altitude.min_feature_flow_px);
  EXPECT_EQ(c.altitude.max_altitude_m, d.altitude.max_altitude_m);
  EXPECT_EQ(c.altitude.angle_of_attack_deg, d.altitude.angle_of_attack_deg);
  EXPECT_EQ(c.use_groundspeed, d.use_groundspeed);
  EXPECT_EQ(c.filter.mode, d.filter.mode);
  EXPECT_EQ(c.filter.gain_per_s, d.filter.gain_per_s);
  EXPECT_EQ(c.filter.acceleration_noise, d.filter.acceleration_noise);
  EXPECT_EQ(c.filter.relative_noise, d.filter.relative_noise);
  EXPECT_EQ(c.filter.shared_relative_sigma, d.filter.shared_relative_sigma);
  EXPECT_EQ(c.filter.consistency_window, d.filter.consistency_window);
  EXPECT_EQ(c.filter.consistency_lags, d.filter.consistency_lags);
  EXPECT_EQ(c.filter.max_sigma_inflation, d.filter.max_sigma_inflation);
  EXPECT_EQ(c.filter.startup_sigma_inflation, d.filter.startup_sigma_inflation);
  EXPECT_EQ(c.altitude.min_relative_sigma, d.altitude.min_relative_sigma);
  EXPECT_EQ(c.altitude.attitude_sigma_deg, d.altitude.attitude_sigma_deg);
  EXPECT_EQ(c.altitude.gyro_bias_sigma_deg_s, d.altitude.gyro_bias_sigma_deg_s);
  EXPECT_EQ(c.altitude.flow_scale_sigma_per_px, d.altitude.flow_scale_sigma_per_px);
  EXPECT_EQ(c.altitude.flow_scale_exact_px, d.altitude.flow_scale_exact_px);
  EXPECT_EQ(c.altitude.sparse_flow_sigma, d.altitude.sparse_flow_sigma);
  EXPECT_EQ(c.altitude.sparse_density, d.altitude.sparse_density);
  EXPECT_EQ(c.altitude.short_flow_sigma, d.altitude.short_flow_sigma);
  EXPECT_EQ(c.altitude.short_flow_px, d.altitude.short_flow_px);
  EXPECT_EQ(c.min_event_density, d.min_event_density);
  EXPECT_EQ(c.velocity.direction_fit, d.velocity.direction_fit);
  EXPECT_EQ(c.velocity.fuse_flow_direction, d.velocity.fuse_flow_direction);
  EXPECT_EQ(c.velocity.ground_velocity_sigma_mps, d.velocity.ground_velocity_sigma_mps);
  EXPECT_EQ(c.velocity.direction_shared_sigma_deg, d.velocity.direction_shared_sigma_deg);
  EXPECT_EQ(c.velocity.direction_sigma_scale, d.velocity.direction_sigma_scale);
  EXPECT_EQ(c.velocity.max_direction_sigma_deg, d.velocity.max_direction_sigma_deg);
  EXPECT_EQ(c.velocity.direction_min_flow_px, d.velocity.direction_min_flow_px);
  EXPECT_EQ(c.velocity.direction_max_roll_deg, d.velocity.direction_max_roll_deg);
  EXPECT_EQ(c.velocity.own_direction_sigma_deg, d.velocity.own_direction_sigma_deg);
  EXPECT_EQ(c.sensors.max_lag_us, d.sensors.max_lag_us);
  EXPECT_EQ(c.sensors.max_telemetry_gap_us, d.sensors.max_telemetry_gap_us);
  EXPECT_EQ(c.sensors.keep_history_us, d.sensors.keep_history_us);
  EXPECT_EQ(c.sensors.forget_above_samples, d.sensors.forget_above_samples);
  EXPECT_EQ(c.threads.accumulate_beside_flow, d.threads.accumulate_beside_flow);
  EXPECT_EQ(c.threads.detect_beside_track, d.threads.detect_beside_track);
  EXPECT_EQ(c.threads.split_accumulation_from, d.threads.split_accumulation_from);
  EXPECT_EQ(c.gyro_bias, d.gyro_bias);
}

TEST(PipelineConfig, AMissingKeyKeepsTheDefault) {
  test::TempDir dir;
  const PipelineConfig c = read_pipeline_config(
                           dir.write("config.yaml",
                                     "%YAML:1.0\ntracker:\n  window: 31\nthreads:\n  accumulate_beside_flow: 1\n")),
                       d;
  EXPECT_EQ(c.flow.tracker.window, cv::Size(31, 31));
  EXPECT_EQ(c.flow.tracker.levels, d.flow.tracker.levels);
  EXPECT_TRUE(c.threads.accumulate_beside_flow);
  EXPECT_EQ(c.threads.split_accumulation_from, d.threads.split_accumulation_from);
  EXPECT_EQ(c.filter.mode, d.filter.mode);
  EXPECT_EQ(c.derotation, d.derotation);
  EXPECT_EQ(c.altitude.aggregation, d.altitude.aggregation);
  EXPECT_EQ(c.accumulator.encoding, d.accumulator.encoding);
  EXPECT_EQ(c.adaptive_slicing, d.adaptive_slicing);
}

TEST(PipelineConfig, TheWeighedMediansKeysAreRead) {
  test::TempDir dir;
  const PipelineConfig c = read_pipeline_config(dir.write(
      "config.yaml",
      "%YAML:1.0\naltitude:\n  min_feature_flow_px: 2.5\n  known_direction_sigma_deg: 0.5\n  project_flow: 1\n"
      "  max_flow_angle_deg: 25\n  max_cross_flow_px: 0.75\n"));
  EXPECT_EQ(c.altitude.min_feature_flow_px, 2.5);
  EXPECT_EQ(c.altitude.max_flow_angle_deg, 25);
  EXPECT_EQ(c.altitude.max_cross_flow_px, 0.75);
  EXPECT_EQ(c.altitude.known_direction_sigma_deg, 0.5);
  EXPECT_TRUE(c.altitude.project_flow);
}

TEST(PipelineConfig, TheDirectionFitIsChosenAndTheGroundPlanesFitSharesTheFocusKeys) {
  test::TempDir dir;
  const PipelineConfig c = read_pipeline_config(
      dir.write("config.yaml",
                "%YAML:1.0\naltitude:\n  direction_fit: \"ground-plane\"\n  direction_min_vectors: 12\n"
                "  direction_max_residual_deg: 15\n  min_depression_deg: 7\n  min_event_density: 0.02\n"
                "  sparse_flow_sigma: 0.07\n  sparse_density: 0.05\n  fuse_flow_direction: 0\n"));
  EXPECT_EQ(c.min_event_density, 0.02);
  EXPECT_EQ(c.altitude.sparse_flow_sigma, 0.07);
  EXPECT_EQ(c.altitude.sparse_density, 0.05);
  EXPECT_EQ(c.velocity.direction_fit, DirectionFit::ground_plane);
  EXPECT_EQ(PipelineConfig{}.velocity.direction_fit, DirectionFit::focus_of_expansion);
  EXPECT_FALSE(c.velocity.fuse_flow_direction);
  EXPECT_TRUE(PipelineConfig{}.velocity.fuse_flow_direction);
  CameraModel camera;
  camera.resolution = {320, 240};
  camera.fx = camera.fy = 250;
  camera.cx = 160;
  camera.cy = 120;
  const GroundPlaneMotionConfig plane = prepared_for(c, camera).velocity.ground_plane;
  EXPECT_EQ(plane.min_vectors, 12);
  EXPECT_EQ(plane.max_residual_deg, 15);
  EXPECT_EQ(plane.min_depression_deg, 7);
  EXPECT_NE(settings_json(c).find("\"direction_fit\":\"ground-plane\""), std::string::npos);
  EXPECT_NE(settings_json(c).find("\"fuse_flow_direction\":false"), std::string::npos);
}

TEST(PipelineConfig, TheFiltersVerticalRateIsReadAndReported) {
  test::TempDir dir;
  EXPECT_TRUE(PipelineConfig{}.filter.use_vertical_rate);
  const PipelineConfig c = read_pipeline_config(
      dir.write("config.yaml", "%YAML:1.0\naltitude_filter:\n  use_vertical_rate: 0\n  terrain_slope_sigma: 0.1\n"));
  EXPECT_FALSE(c.filter.use_vertical_rate);
  EXPECT_EQ(c.filter.terrain_slope_sigma, 0.1);
  EXPECT_NE(settings_json(c).find("\"filter_vertical_rate\":false"), std::string::npos) << settings_json(c);
  try {
    read_pipeline_config(dir.write("config.yaml", "altitude_filter:\n  terrain_slope_sigma: 2\n"));
    ADD_FAILURE() << "a slope of 200 % was taken";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("altitude_filter.terrain_slope_sigma"), std::string::npos) << e.what();
  }
}

TEST(PipelineConfig, BadValuesNameFileAndKey) {
  test::TempDir dir;
  const std::pair<std::string, std::string> cases[] = {
      {"tracker:\n  window: big\n", "key 'tracker.window' must be an integer"},
      {"derotation: \"euler\"\n", "unknown derotation method 'euler'"},
      {"altitude:\n  aggregation: \"mode\"\n", "unknown altitude aggregation"},
      {"altitude:\n  direction_fit: \"foe\"\n", "key 'altitude.direction_fit' unknown direction fit 'foe'"},
      {"altitude:\n  min_event_density: -0.1\n", "altitude.min_event_density' must be 0..1000, got -0.1"},
      {"altitude:\n  sparse_flow_sigma: -1\n", "sparse_flow_sigma"},
      {"adaptive_slicing:\n  min_window_ms: 60\n", "key 'adaptive_slicing.min_window_ms' must be >= 1 and at most"},
      {"tracker:\n  levels: 0\n", "key 'tracker.levels' must be 1..8, got 0"},
      {"tracker:\n  binning: 3\n", "key 'tracker.binning' must be 1 or 2, got 3"},
      {"tracker:\n  min_local_events: 0\n", "key 'tracker.min_local_events' must be at least 1, got 0"},
      {"tracker:\n  local_event_times: 2\n", "tracker.local_event_times"},
      {"tracker:\n  event_times_per_pixel: -1\n", "key 'tracker.event_times_per_pixel' must be 0..1000000, got -1"},
      {"gyro_bias: [1, 2]\n", "gyro_bias"},
      {"threads:\n  split_accumulation_from: -5\n", "threads.split_accumulation_from"},
      {"threads:\n  accumulate_beside_flow: yes\n", "threads.accumulate_beside_flow"},
      {"accumulator:\n  encoding: \"signed\"\n",
       "key 'accumulator.encoding' unknown edge encoding 'signed' (count, polarity)"},
      {"sensors:\n  max_telemetry_gap_ms: 0\n", "key 'sensors.max_telemetry_gap_ms' must be > 0"},
      {"sensors:\n  forget_above_samples: -1\n", "sensors.forget_above_samples"},
      {"slicer:\n  window_msx: 5\n", "unknown key 'slicer.window_msx' (did you mean 'slicer.window_ms'?)"},
      {"trackr:\n  window: 31\n", "unknown key 'trackr'"},
      {"slicer: 5\n", "key 'slicer' must be a block of keys"},
      {"features:\n  max_corners: 15.5\n", "key 'features.max_corners' must be an integer"},
      {"slicer:\n  window_ms: 1e300\n", "key 'slicer.window_ms' must be a finite number of milliseconds"},
      {"gyro_bias: [0, \"x\", 0]\n", "gyro_bias"},
      {"accumulator:\n  max_events_per_slice: -1\n", "key 'accumulator.max_events_per_slice' must be >= 0"},
      {"accumulator:\n  max_events_per_slice: many\n", "key 'accumulator.max_events_per_slice' must be an integer"},
  };
  for (const auto& [text, expected] : cases) {
    const auto p = dir.write("config.yaml", "%YAML:1.0\n" + text);
    try {
      read_pipeline_config(p);
      ADD_FAILURE() << "accepted: " << text;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("config.yaml"), std::string::npos);
    }
  }
}

TEST(PipelineConfig, RangeErrorsNameTheKeysLineAndColumnAndAReadableNumber) {
  test::TempDir dir;
  const auto error = [&](const std::string& text) -> InputError {
    try {
      read_pipeline_config(dir.write("config.yaml", "%YAML:1.0\n" + text));
    } catch (const InputError& e) {
      return e;
    }
    ADD_FAILURE() << "accepted: " << text;
    return InputError("", "");
  };
  // A stage's range error, at the key it names (the stage's microseconds are the file's ms).
  const InputError levels = error("tracker:\n  levels: 9\n");
  EXPECT_EQ(levels.position(), 3);
  EXPECT_EQ(levels.column(), 11);
  EXPECT_EQ(levels.message(), "key 'tracker.levels' must be 1..8, got 9");
  const InputError lag = error("sensors:\n  max_lag_ms: -5\n");
  EXPECT_EQ(lag.position(), 3);
  EXPECT_EQ(lag.message(), "key 'sensors.max_lag_ms' must be >= 0");
  const InputError residual = error("altitude:\n  direction_max_residual_deg: 0\n");
  EXPECT_EQ(residual.position(), 3) << residual.what();
  // A huge value reads as one, not as 301 digits.
  const InputError gain = error("altitude_filter:\n  gain_per_s: 1e300\n");
  EXPECT_EQ(gain.position(), 3);
  EXPECT_NE(gain.message().find("got 1e+300"), std::string::npos) << gain.what();
  EXPECT_LT(gain.message().size(), 100u);
  // A misspelt block is nearest to the block, not to some other key.
  EXPECT_NE(std::string(error("slicerr:\n  window_ms: 20\n").what()).find("(did you mean 'slicer'?)"),
            std::string::npos);
  // A gyro bias is a few deg/s at most: 1e308 rad/s is a slip, not a calibration.
  const InputError bias = error("gyro_bias: [1e308, 0, 0]\n");
  EXPECT_EQ(bias.position(), 2);
  EXPECT_NE(bias.message().find("at most 1 rad/s each, got 1e+308"), std::string::npos) << bias.what();
  EXPECT_NO_THROW(read_pipeline_config(dir.write("config.yaml", "gyro_bias: [0.01, -0.02, 0.005]\n")));
}

TEST(PipelineConfig, TheCapIsACountOrAutoAndTheReportRecordsIt) {
  test::TempDir dir;
  const PipelineConfig n =
      read_pipeline_config(dir.write("n.yaml", "%YAML:1.0\naccumulator:\n  max_events_per_slice: 250000\n"));
  EXPECT_EQ(n.shedding.max_events, 250'000u);
  EXPECT_FALSE(n.auto_shedding);
  EXPECT_TRUE(sheds(n));
  EXPECT_NE(settings_json(n).find("\"max_events_per_slice\":250000"), std::string::npos) << settings_json(n);
  const PipelineConfig a =
      read_pipeline_config(dir.write("a.yaml", "%YAML:1.0\naccumulator:\n  max_events_per_slice: auto\n"));
  EXPECT_TRUE(a.auto_shedding);
  EXPECT_NE(settings_json(a).find("\"max_events_per_slice\":\"auto\""), std::string::npos);
  EXPECT_FALSE(sheds(PipelineConfig{}));
}

TEST(PipelineConfig, ThePreviousSpellingOfDetectionBesideTrackingStillReads) {
  test::TempDir dir;
  EXPECT_TRUE(
      read_pipeline_config(dir.write("a.yaml", "%YAML:1.0\ntracker:\n  pipelined: 1\n")).threads.detect_beside_track);
  EXPECT_TRUE(read_pipeline_config(dir.write("b.yaml", "%YAML:1.0\nthreads:\n  detect_beside_track: 1\n"))
                  .threads.detect_beside_track);
}

TEST(PipelineConfig, ThreadsMapToTheSchedule) {
  PipelineConfig c;
  EXPECT_EQ(threads_of(c), 1);
  set_threads(c, 2);
  EXPECT_TRUE(c.threads.accumulate_beside_flow);
  EXPECT_FALSE(c.threads.detect_beside_track);
  EXPECT_EQ(threads_of(c), 2);
  set_threads(c, 8);
  EXPECT_EQ(threads_of(c), 3);
  EXPECT_THROW(set_threads(c, 0), ConfigError);
  EXPECT_EQ(opencv_threads_for(1), 1);
  EXPECT_EQ(opencv_threads_for(4), 3);
}

TEST(PipelineConfig, DecodingThreadsTakeOnlyTheCoresThePipelineLeaves) {
  // On 2 cores a 2-thread pipeline leaves none: the calling thread decodes alone.
  EXPECT_EQ(io_threads_beside(2, 2, 2), 1);
  EXPECT_EQ(io_threads_beside(2, 3, 2), 1);
  // A sequential pipeline leaves one: the caller and one more.
  EXPECT_EQ(io_threads_beside(2, 1, 2), 2);
  EXPECT_EQ(io_threads_beside(8, 1, 2), 2);
  // Never more than asked, never none.
  EXPECT_EQ(io_threads_beside(3, 2, 8), 3);
  EXPECT_EQ(io_threads_beside(8, 2, 4), 3);
  EXPECT_EQ(io_threads_beside(1, 1, 64), 1);
  EXPECT_EQ(io_threads_beside(0, 1, 4), 1);
  // The cores unknown: as asked.
  EXPECT_EQ(io_threads_beside(4, 2, 0), 4);
  EXPECT_EQ(io_threads_beside(0, 2, 0), 1);
}

TEST(PipelineConfig, PreparedForTheCameraTakesItsSizeAndTilt) {
  CameraModel camera;
  camera.resolution = {346, 260};
  camera.fx = camera.fy = 250;
  camera.cx = 173;
  camera.cy = 130;
  camera.tilt_deg = 30;
  PipelineConfig c;
  c.slicer.window_us = 13'000;
  const PipelineConfig p = prepared_for(c, camera);
  EXPECT_EQ(p.accumulator.resolution, camera.resolution);
  EXPECT_EQ(p.altitude.tilt_deg, 30);
  EXPECT_EQ(p.slicer.window_us, c.adaptive.initial_window_us);  // adaptive: the controller's start
  EXPECT_EQ(p.flow.background, 0);                              // count encoding: binning keeps 0 as the empty value
  c.adaptive_slicing = false;
  EXPECT_EQ(prepared_for(c, camera).slicer.window_us, 13'000);
  c.accumulator.encoding = EdgeEncoding::polarity;
  c.accumulator.neutral = 120;
  EXPECT_EQ(prepared_for(c, camera).flow.background, 120);
  camera.fx = -1;
  EXPECT_THROW(prepared_for(c, camera), ConfigError);
}

}  // namespace
}  // namespace evalt
