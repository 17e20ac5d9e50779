// The study's grids: every flight and variant a spec's lists multiply into, and the
// identities (content hashes of their settings) that name their results, so that a study
// resumes and a changed spec re-runs only what it changes.
#include "evalt/study/study.hpp"

#include <algorithm>
#include <cinttypes>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "evalt/core/error.hpp"
#include "evalt/pipeline/pipeline_config.hpp"
#include "evalt/sim/flight_simulator.hpp"
#include "study/study_spec_reader.hpp"

namespace evalt::study_detail {
namespace {

namespace fs = std::filesystem;

/// `x` as a person reads it, in messages: 0.3 rather than canonical's 0.29999999999999999.
std::string shown(double x) {
  char out[40];
  std::snprintf(out, sizeof out, "%.15g", x);
  return out;
}

/// A file's bytes (empty when it cannot be read: the simulator names it then).
std::string read_file_bytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

/// The canonical settings of a flight whatever the spec leaves out: every key with its
/// value, so that a key added with its default value changes no flight's id.
std::string flight_identity(const StudyFlight& f) {
  const sim::FlightSimulatorConfig& c = f.simulator;
  std::string s = "evalt-study-flight-1\n";
  const auto add = [&](const char* key, const std::string& value) { s.append(key).append("=").append(value) += '\n'; };
  add("simulator", std::to_string(sim::simulator_version));
  add("scenario", std::string(sim::to_string(c.scenario)));
  add("duration", canonical(c.duration_s));
  add("seed", std::to_string(c.seed));
  add("resolution", std::to_string(c.resolution.width) + "x" + std::to_string(c.resolution.height));
  add("efps", std::to_string(c.efps));
  add("sensitivity", std::string(sim::to_string(c.sensitivity)));
  add("lux", canonical(c.lux));
  // The image's bytes, not its path: the same flight wherever the spec and its images lie.
  add("texture", c.texture ? content_id(read_file_bytes(*c.texture)) : "");
  add("texture_scale", canonical(c.texture_metres_per_pixel));
  add("buildings", std::to_string(c.buildings));
  add("tilt_deg", canonical(c.tilt_deg));
  add("fov_deg", canonical(c.horizontal_fov_deg));
  add("step_px", canonical(c.max_step_px));
  add("keyframe_px", canonical(c.keyframe_px));
  add("gyro_bias_deg_s", canonical(f.faults.gyro_bias_deg_s));
  add("time_offset_ms", canonical(f.faults.time_offset_ms));
  add("telemetry_dropout_s", canonical(f.faults.telemetry_dropout_s));
  add("imu_dropout_s", canonical(f.faults.imu_dropout_s));
  add("airspeed_error_m_s", canonical(f.faults.airspeed_error_m_s));
  // Keys added later count only when set, so that the flights of older specs keep their ids
  // (and their cached results).
  if (c.start_s != 0) add("start", canonical(c.start_s));
  if (!f.faults.ground_velocity) add("ground_velocity", "0");
  if (c.distortion[0] != 0) add("distortion_k1", canonical(c.distortion[0]));
  if (c.wind_ned[0] != 0) add("wind_n", canonical(c.wind_ned[0]));
  if (c.wind_ned[1] != 0) add("wind_e", canonical(c.wind_ned[1]));
  if (c.angle_of_attack_deg != 3) add("aoa_deg", canonical(c.angle_of_attack_deg));
  if (c.gust_mps != 0) add("gust", canonical(c.gust_mps));
  if (c.sideslip_deg != 0) add("sideslip_deg", canonical(c.sideslip_deg));
  if (c.turn_coordination != 1) add("turn_coordination", canonical(c.turn_coordination));
  if (c.interpolation != sim::Interpolation::hermite)
    add("interpolation", std::string(sim::to_string(c.interpolation)));
  if (c.band_stride != 1) add("band_stride", std::to_string(c.band_stride));
  if (c.sensor_start != sim::SensorStart::first_image) add("sensor_start", std::string(sim::to_string(c.sensor_start)));
  if (f.densify != 1) add("densify", canonical(f.densify));
  return s;
}

/// The canonical settings of a variant: its overrides, and what else decides its results.
std::string variant_identity(const StudySpec& spec, const std::string& overrides) {
  // The truth floor decides the figures too: part of every result's identity.
  // The pipeline's version too: the same overrides mean another pipeline when a default changes.
  return "evalt-study-variant-1\npipeline=" + std::to_string(pipeline_version) +
         "\nmin_gt_m=" + canonical(spec.min_gt_m) + "\n" + overrides;
}

/// A leaf of a variant whose value is a list to multiply: its path and values.
struct SweptLeaf {
  std::vector<std::string> path;
  std::vector<YAML::Node> values;
};

std::string dotted_path(const std::vector<std::string>& path) {
  std::string out;
  for (const auto& p : path) out.append(out.empty() ? "" : ".").append(p);
  return out;
}

void find_swept(const Where& where, const YAML::Node& node, std::vector<std::string>& path,
                std::vector<SweptLeaf>& out) {
  if (node.IsMap()) {
    for (const auto& [key, value] : entries(where, node, "a variant")) {
      path.push_back(key);
      find_swept(where, value, path, out);
      path.pop_back();
    }
    return;
  }
  if (!node.IsSequence()) return;
  const std::string dotted = dotted_path(path);
  // A key whose value is itself a list multiplies only as a list of lists.
  const bool list_valued = dotted == "gyro_bias";
  if (list_valued && node.size() > 0 && !node[0].IsSequence()) return;
  if (node.size() == 0) where.fail(node, "key '" + dotted + "' is an empty list: give at least one value");
  SweptLeaf leaf{path, {}};
  for (const auto& e : node) leaf.values.push_back(e);
  out.push_back(std::move(leaf));
}

std::string scalar_text(const YAML::Node& n) {
  if (n.IsScalar()) return n.Scalar();
  YAML::Emitter e;
  e << YAML::Flow << n;
  return e.c_str();
}

/// `node` with the leaf at `path` replaced by `value`.
void set_leaf(YAML::Node node, const std::vector<std::string>& path, std::size_t at, const YAML::Node& value) {
  if (at + 1 == path.size()) {
    node[path[at]] = YAML::Clone(value);
    return;
  }
  set_leaf(node[path[at]], path, at + 1, value);
}

}  // namespace

std::string content_id(std::string_view text) {
  std::uint64_t h = 14695981039346656037ull;
  for (const char c : text) {
    h ^= static_cast<unsigned char>(c);
    h *= 1099511628211ull;
  }
  char out[17];
  std::snprintf(out, sizeof out, "%016" PRIx64, h);
  return out;
}

std::string canonical(double x) {
  char out[40];
  std::snprintf(out, sizeof out, "%.17g", x);
  return out;
}

void add_flights(const Where& where, const fs::path& spec_dir, const YAML::Node& block, const FlightGrid& grid,
                 StudySpec& spec) {
  const bool has_keyframe =
      std::any_of(grid.begin(), grid.end(), [](const auto& g) { return g.first == "keyframe_px"; });
  std::vector<std::size_t> pick(grid.size(), 0);
  while (true) {
    StudyFlight flight;
    for (std::size_t i = 0; i < grid.size(); ++i)
      set_flight_key(where, spec_dir, grid[i].first, grid[i].second[pick[i]], flight);
    for (std::size_t i = 0; i < grid.size(); ++i)
      flight.params.emplace_back(grid[i].first, grid[i].second[pick[i]].Scalar());
    sim::FlightSimulatorConfig& c = flight.simulator;
    if (!has_keyframe) c.keyframe_px = c.max_step_px;  // every image rendered unless asked
    if (!(c.keyframe_px >= c.max_step_px && c.keyframe_px <= 64 * c.max_step_px)) {
      where.fail(block, "key 'keyframe_px' must be step_px (" + canonical(c.max_step_px) + ") .. 64 step_px, not " +
                            canonical(c.keyframe_px));
    }
    const double length = sim::scenario_length_s(c.scenario);
    if (c.duration_s <= 0 && !(c.start_s < length)) {
      where.fail(block, "key 'start' (" + canonical(c.start_s) + " s) is past the scenario's end (" +
                            canonical(length) + " s)");
    }
    if (c.start_s + c.duration_s >= 3600) where.fail(block, "start + duration must be under 3600 s");
    // A fault that removes a whole log fails the flight after its simulation, and every retry
    // the same way: refused here, where the spec can still be mended.
    const double flight_s = c.duration_s > 0 ? c.duration_s : length - c.start_s;
    const auto value_of = [&](const char* key) {  // the flight's value of `key`, for the message's place
      for (std::size_t i = 0; i < grid.size(); ++i) {
        if (grid[i].first == key) return grid[i].second[pick[i]];
      }
      return block;
    };
    for (const auto& [key, seconds] : {std::pair{"telemetry_dropout_s", flight.faults.telemetry_dropout_s},
                                       std::pair{"imu_dropout_s", flight.faults.imu_dropout_s}}) {
      if (seconds >= flight_s) {
        where.fail(value_of(key), std::string("key '") + key + "' (" + shown(seconds) +
                                      " s) must be shorter than the flight (" + shown(flight_s) + " s): it leaves no " +
                                      (key[0] == 't' ? "telemetry" : "IMU samples"));
      }
    }
    if (std::abs(flight.faults.time_offset_ms) * 1e-3 >= flight_s) {
      where.fail(value_of("time_offset_ms"), "key 'time_offset_ms' (" + shown(flight.faults.time_offset_ms) +
                                                 " ms) must be shorter than the flight (" + shown(flight_s) +
                                                 " s): the logs would not overlap the events");
    }
    if (c.interpolation == sim::Interpolation::warp && c.buildings > 0) {
      where.fail(block, "key 'interpolation': warp reprojects over flat ground, not with buildings");
    }
    if (c.band_stride > 1 && (c.keyframe_px != c.max_step_px || c.interpolation != sim::Interpolation::hermite)) {
      where.fail(block, "key 'band_stride': bands render their own images, not with keyframe_px or the warp");
    }
    try {
      (void)sim::simulated_camera(c);
    } catch (const ConfigError& e) {
      where.fail(block, e.what());
    }
    // As the simulator will at the flight's start, but before any flight of the study runs.
    try {
      sim::check_simulator_memory(c, sim::usable_memory_bytes());
    } catch (const ConfigError& e) {
      std::string why = e.what();
      if (why.rfind("simulate: ", 0) == 0) why.erase(0, 10);
      where.fail(value_of("resolution"), "key 'resolution': " + why);
    }
    flight.id = content_id(flight_identity(flight));
    spec.flights.push_back(std::move(flight));
    std::size_t i = grid.size();
    while (i > 0 && ++pick[i - 1] == grid[i - 1].second.size()) pick[--i] = 0;
    if (i == 0) break;
  }
}

void add_variants(const Where& where, const std::string& name, const YAML::Node& node, StudySpec& spec) {
  if (node && !node.IsNull() && !node.IsMap()) {
    where.fail(node, "variant '" + name + "' must be a block of config keys (or {})");
  }
  std::vector<SweptLeaf> swept;
  std::vector<std::string> path;
  if (node && node.IsMap()) find_swept(where, node, path, swept);
  double combinations = 1;
  for (const SweptLeaf& leaf : swept) combinations *= static_cast<double>(leaf.values.size());
  if (combinations + static_cast<double>(spec.variants.size()) > 10'000) {
    where.fail(node, "variant '" + name + "': the variants' grid has over 10,000 variants");
  }
  std::vector<std::size_t> pick(swept.size(), 0);
  while (true) {
    YAML::Node chosen = node && node.IsMap() ? YAML::Clone(node) : YAML::Node(YAML::NodeType::Map);
    std::string suffix;
    for (std::size_t i = 0; i < swept.size(); ++i) {
      set_leaf(chosen, swept[i].path, 0, swept[i].values[pick[i]]);
      suffix.append(suffix.empty() ? "" : ",")
          .append(dotted_path(swept[i].path))
          .append("=")
          .append(scalar_text(swept[i].values[pick[i]]));
    }
    StudyVariant v;
    v.name = suffix.empty() ? name : name + "[" + suffix + "]";
    YAML::Emitter e;
    e << chosen;
    v.overrides = chosen.size() == 0 ? std::string("{}") : std::string(e.c_str());
    v.id = content_id(variant_identity(spec, v.overrides));
    try {
      v.config = read_pipeline_config_text(v.overrides, where.file);
    } catch (const InputError& err) {
      where.fail(node ? node : YAML::Node(), "variant '" + v.name + "': " + err.message());
    }
    spec.variants.push_back(std::move(v));
    // The next combination, the last list varying fastest.
    std::size_t i = swept.size();
    while (i > 0 && ++pick[i - 1] == swept[i - 1].values.size()) pick[--i] = 0;
    if (i == 0) break;
  }
}

}  // namespace evalt::study_detail
