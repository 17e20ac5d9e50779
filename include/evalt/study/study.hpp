#pragma once
/// @file
/// A study: simulated flights times pipeline variants, each flight simulated once and run by
/// every variant, the way the thesis' figures were made (MRE against the event rate, the
/// sensitivity, an ablation). A spec (YAML) names the flights and the variants; any value may
/// be a list, and lists multiply into a grid. Results are kept per flight and variant under
/// content hashes, so that a study resumes where it stopped and a changed spec re-runs only
/// what it changes.
///
/// The spec:
///
///     name: efps                 # optional: the study's title
///     min_gt_m: 1                # optional: errors only where the truth is at least this
///     flights:                   # the simulator's settings, as `evalt simulate` takes them
///       scenario: mission        # mission, cruise, turn, landing, rotation
///       duration: 10             # s; 0: the scenario's own length from the start
///       start: 0                 # s into the scenario where the flight begins
///       seed: [1, 2, 3]          # a list: one flight per value
///       resolution: 320x240
///       efps: [100, 1000, 15000]
///       sensitivity: medium      # very-low .. very-high
///       lux: 1000
///       texture: ground.png      # relative to the spec's folder; absent: the procedural ground
///       texture_scale: 0.05      # m per texture pixel
///       buildings: 0
///       tilt_deg: 45
///       fov_deg: 71.6
///       distortion_k1: 0         # the lens' radial distortion (barrel: negative)
///       wind_n: 0                # steady wind, m/s towards north and east: the ground
///       wind_e: 0                #   velocity differs from the airspeed along the nose
///       gust: 0                  # horizontal gusts on the wind, m/s rms per component
///       aoa_deg: 3               # the airframe's angle of attack
///       step_px: 0.5             # image motion between the images the event camera sees
///       keyframe_px: 0.5         # between rendered images, step_px .. 64 step_px; the others
///                                #   interpolated (0.25 and 1: twice as long as the default)
///       interpolation: hermite   # or warp: reprojected over the ground (no buildings;
///                                #   keyframe_px 8: 0.6-0.8 times as fast as every image rendered)
///       band_stride: 1           # up to this many images between renders of a band of 16
///                                #   rows whose own motion allows (16: 1.2-1.5 times as fast)
///       sensor_start: first-image  # or settled (each pixel at a random point between events)
///                                #   or elsewhere (switched on over other ground)
///       gyro_bias_deg_s: 0       # faults put into the logs the run reads (never the truth):
///       time_offset_ms: 0        #   a constant gyro bias on every axis, a clock offset of
///       telemetry_dropout_s: 0   #   the IMU and telemetry, a gap of that length in the
///       imu_dropout_s: 0         #   middle of the flight,
///       airspeed_error_m_s: 0    #   a constant airspeed error (wind along the nose)
///     variants:                  # name: config overrides in data/config.yaml's keys
///       default: {}
///       thesis-lk: {tracker: {window: 50, levels: 5}}
///       windows: {slicer: {window_ms: [10, 25]}}   # lists multiply here too
///
/// `gyro_bias` (a list of three) multiplies only as a list of lists.
///
/// A suite of unlike flights gives `flights` as a list of such blocks, each with a `group` key
/// naming it (a label that changes nothing simulated); each block is a grid of its own, and the
/// summary has a row per group and a verdict over the whole suite:
///
///     flights:
///       - {group: cruise, scenario: cruise, duration: 8, seed: [1, 2]}
///       - {group: bank-start, scenario: mission, start: 48, duration: 6}

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "evalt/pipeline/pipeline_config.hpp"
#include "evalt/sim/flight_simulator.hpp"

namespace evalt {

/// Faults put into a simulated flight's IMU and telemetry logs (never into its truth).
struct StudyFaults {
  double gyro_bias_deg_s = 0;      ///< added to every gyro axis
  double time_offset_ms = 0;       ///< added to the IMU and telemetry times
  double telemetry_dropout_s = 0;  ///< telemetry missing for this long, centred on the flight's middle
  double imu_dropout_s = 0;        ///< the same for the IMU
  double airspeed_error_m_s = 0;   ///< added to the airspeed
  /// false: the telemetry keeps only the airspeed and the attitude, no ground velocity or ground
  /// speed, as a fixed-wing log without the GPS's velocity (the velocity then comes from the
  /// flow's direction, or the nose).
  bool ground_velocity = true;
};

/// Puts `faults` into `logs` (sorted by time; the truth is left alone).
void apply_faults(FlightLogs& logs, const StudyFaults& faults);

/// One flight of the grid.
struct StudyFlight {
  std::string id;                                           ///< hash of the settings: a folder name
  std::vector<std::pair<std::string, std::string>> params;  ///< the spec's keys and this flight's values
  sim::FlightSimulatorConfig simulator;
  StudyFaults faults;
  /// Each event repeated about this many times where the run reads them, beside its pixel
  /// (`DensifiedEventSource`): a denser camera on the same flight, simulated once per value.
  double densify = 1;
};

/// One pipeline variant of the grid.
struct StudyVariant {
  std::string name;       ///< the spec's name, with the values of its lists: `windows[slicer.window_ms=10]`
  std::string id;         ///< hash of the overrides
  std::string overrides;  ///< as YAML
  PipelineConfig config;
};

struct StudySpec {
  std::filesystem::path path;
  /// The hash of the spec file's bytes as read: a study's jobs read the spec again and run only
  /// where it is still the one their study read.
  std::string hash;
  std::string name;
  double min_gt_m = 1.0;
  std::vector<std::string> flight_keys;  ///< the keys the spec gives, in its order
  std::vector<std::string> swept_keys;   ///< of those, the ones given as lists of two or more
  bool suite = false;                    ///< `flights` was a list of groups (`group` is swept first)
  std::vector<StudyFlight> flights;      ///< the grid, the first key varying slowest
  std::vector<StudyVariant> variants;
};

/// Reads and checks a spec: every key known, every value in range, before anything runs.
/// Throws `InputError` naming the file, the line and column, the key and the reason, and,
/// where `expected_hash` is given, naming both hashes when the file's bytes hash otherwise (a
/// spec edited after its study began: a job must run what its study read).
StudySpec read_study_spec(const std::filesystem::path& path, const std::string& expected_hash = {});

/// Where the result of `flight` run by `variant` is kept under a study's output folder.
std::filesystem::path study_result_path(const std::filesystem::path& out, const StudyFlight& flight,
                                        const StudyVariant& variant);
/// True when every variant of `flight` has its result under `out`.
bool study_flight_done(const StudySpec& spec, const std::filesystem::path& out, const StudyFlight& flight);

/// Simulates `flight` into a scratch folder under `out` (removed after), runs every variant
/// whose result is missing, and writes each result as it completes (atomically: a killed run
/// leaves none). `progress`, when set, is called with the variant about to run.
void run_study_flight(const StudySpec& spec, const std::filesystem::path& out, const StudyFlight& flight,
                      const std::function<void(const StudyVariant&)>& progress = {});

/// What `write_study_outputs` found.
struct StudyCollection {
  std::int64_t rows = 0;     ///< flight x variant results written
  std::int64_t missing = 0;  ///< results not found
  /// The first of them (at most 10) as `FLIGHT/VARIANT`, the flight's id and the variant's name.
  std::vector<std::string> missing_results;
};

/// Writes `results.csv` (a row per flight and variant: `flight` (its id), the flight's
/// parameters, `variant`, the report's keys but the timings, `mre_raw` and `coverage_raw` of
/// the unfiltered estimate, `fresh_fraction, held_fraction, within_2sigma`, and last the
/// timings `realtime_fraction, mean_process_ms`) and `summary.md` (MRE mean, standard deviation
/// and worst over the seeds, per variant and value of the swept keys; for a suite also the
/// median and worst flight, the flights the filter made worse, the lowest coverage and the
/// 2-sigma fraction per variant) into `out`, from the results found there.
StudyCollection write_study_outputs(const StudySpec& spec, const std::filesystem::path& out);

}  // namespace evalt
