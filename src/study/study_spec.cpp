// Reading a study spec: the YAML checked key by key, and the top-level keys and blocks; the
// grids it describes are built in study_grid.cpp.
#include "evalt/study/study.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <fstream>
#include <iterator>
#include <set>
#include <sstream>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/yaml.h>

#include "evalt/core/error.hpp"
#include "study/study_spec_reader.hpp"

namespace evalt {
namespace {

namespace fs = std::filesystem;
using study_detail::add_flights;
using study_detail::add_variants;
using study_detail::entries;
using study_detail::FlightGrid;
using study_detail::Where;

/// Deeper than any spec needs; an alias inside its own anchor (`&c [*c]`) nests forever.
constexpr int max_spec_depth = 64;

/// Counts the nodes under `n` as a walk meets them, aliases again at each use, up to `budget`:
/// a few lines of YAML aliases can stand for billions of values. Fails where the nodes nest
/// deeper than max_spec_depth.
std::size_t walked_nodes(const Where& where, const YAML::Node& n, std::size_t budget, int depth = 0) {
  if (depth > max_spec_depth) {
    where.fail(n, "nested deeper than " + std::to_string(max_spec_depth) + " levels (an alias inside its own anchor?)");
  }
  std::size_t count = 1;
  if (n.IsMap() || n.IsSequence()) {
    for (const auto& child : n) {
      if (count > budget) break;
      if (n.IsMap()) {
        count += walked_nodes(where, child.first, budget - count, depth + 1) +
                 walked_nodes(where, child.second, budget - count, depth + 1);
      } else {
        count += walked_nodes(where, child, budget - count, depth + 1);
      }
    }
  }
  return count;
}

/// The values a grid key takes: a scalar, or a non-empty list of scalars.
std::vector<YAML::Node> values_of(const Where& where, const std::string& key, const YAML::Node& v) {
  if (v.IsScalar()) return {v};
  if (!v.IsSequence()) where.fail(v, "key '" + key + "' must be a value or a list of values");
  if (v.size() == 0) where.fail(v, "key '" + key + "' is an empty list: give at least one value");
  std::vector<YAML::Node> out;
  for (const auto& e : v) {
    if (!e.IsScalar()) where.fail(e, "key '" + key + "': each value of the list must be a single value");
    out.push_back(e);
  }
  return out;
}

double number_at(const Where& where, const std::string& key, const YAML::Node& v, double lo, double hi) {
  const std::string& text = v.Scalar();
  // As the pipeline's config reader: only a plain scalar is a number ('0.3', "1", !!float 2 and
  // a block scalar are texts), so that a value reads the same in a spec and in a config.
  if (v.Tag() != "?") {
    where.fail(v, "key '" + key + "' must be a number, not the quoted or tagged text '" + text + "' (write it bare)");
  }
  std::size_t used = 0;
  double x = std::nan("");
  try {
    x = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != text.size() || text.empty() || !std::isfinite(x)) {
    where.fail(v, "key '" + key + "' must be a number, not '" + text + "'");
  }
  if (!(x >= lo && x <= hi)) {
    char range[96];
    std::snprintf(range, sizeof range, " must be in [%g, %g], got %s", lo, hi, text.c_str());
    where.fail(v, "key '" + key + "'" + range);
  }
  return x;
}

std::int64_t integer_at(const Where& where, const std::string& key, const YAML::Node& v, double lo, double hi) {
  const double x = number_at(where, key, v, lo, hi);
  if (x != std::floor(x) || v.Scalar().find_first_of(".eE") != std::string::npos) {
    where.fail(v, "key '" + key + "' must be a whole number, not '" + v.Scalar() + "'");
  }
  return static_cast<std::int64_t>(x);
}

/// Counts a spec's YAML documents without building them, remembering where the second begins.
class DocumentCounter final : public YAML::EventHandler {
public:
  int documents = 0;
  YAML::Mark second;
  void OnDocumentStart(const YAML::Mark& m) override {
    if (++documents == 2) second = m;
  }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark&, YAML::anchor_t) override {}
  void OnAlias(const YAML::Mark&, YAML::anchor_t) override {}
  void OnScalar(const YAML::Mark&, const std::string&, YAML::anchor_t, const std::string&) override {}
  void OnSequenceStart(const YAML::Mark&, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {}
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark&, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {}
  void OnMapEnd() override {}
};

/// Refuses a name that would break the lines and tables of summary.md and results.csv: a
/// control character (a line break) or a '|' (a table's column).
void check_name(const Where& where, const YAML::Node& at, const std::string& what, const std::string& name) {
  for (const char c : name) {
    const auto u = static_cast<unsigned char>(c);
    if (u < 0x20 || u == 0x7f || c == '|') {
      char shown[8];
      std::snprintf(shown, sizeof shown, c == '|' ? "'|'" : "0x%02x", u);
      where.fail(at, what + " must not hold a control character or '|' (a row of summary.md's tables), found " + shown);
    }
  }
}

}  // namespace

namespace study_detail {

std::vector<std::pair<std::string, YAML::Node>> entries(const Where& where, const YAML::Node& map,
                                                        const std::string& what) {
  std::vector<std::pair<std::string, YAML::Node>> out;
  if (!map || map.IsNull()) return out;
  if (!map.IsMap()) where.fail(map, what + " must be a block of keys (key: value lines)");
  std::set<std::string> seen;
  for (const auto& kv : map) {
    if (!kv.first.IsScalar()) where.fail(kv.first, what + ": a key must be a name");
    const std::string key = kv.first.Scalar();
    if (!seen.insert(key).second) where.fail(kv.first, "key '" + key + "' given twice");
    out.emplace_back(key, kv.second);
  }
  return out;
}

std::string set_flight_key(const Where& where, const fs::path& spec_dir, const std::string& key, const YAML::Node& v,
                           StudyFlight& flight) {
  sim::FlightSimulatorConfig& c = flight.simulator;
  StudyFaults& f = flight.faults;
  const auto number = [&](double lo, double hi) { return number_at(where, key, v, lo, hi); };
  try {
    if (key == "scenario") {
      c.scenario = sim::parse_scenario(v.Scalar());
      return std::string(sim::to_string(c.scenario));
    }
    if (key == "sensitivity") {
      c.sensitivity = sim::parse_sensitivity(v.Scalar());
      return std::string(sim::to_string(c.sensitivity));
    }
    if (key == "interpolation") {
      c.interpolation = sim::parse_interpolation(v.Scalar());
      return std::string(sim::to_string(c.interpolation));
    }
    if (key == "sensor_start") {
      c.sensor_start = sim::parse_sensor_start(v.Scalar());
      return std::string(sim::to_string(c.sensor_start));
    }
  } catch (const ConfigError& e) {
    where.fail(v, "key '" + key + "': " + e.what());
  }
  if (key == "duration") return canonical(c.duration_s = number(0, 3600));
  if (key == "group") return v.Scalar();  // a label: it changes nothing simulated
  if (key == "densify") return canonical(flight.densify = number(0.01, 100));
  if (key == "start") return canonical(c.start_s = number(0, 3600));
  if (key == "distortion_k1") return canonical(c.distortion[0] = number(-1, 1));
  if (key == "wind_n") return canonical(c.wind_ned[0] = number(-50, 50));
  if (key == "wind_e") return canonical(c.wind_ned[1] = number(-50, 50));
  if (key == "aoa_deg") return canonical(c.angle_of_attack_deg = number(-15, 15));
  if (key == "sideslip_deg") return canonical(c.sideslip_deg = number(-15, 15));
  if (key == "turn_coordination") return canonical(c.turn_coordination = number(0, 1));
  if (key == "gust") return canonical(c.gust_mps = number(0, 20));
  if (key == "seed") {
    c.seed = static_cast<std::uint64_t>(integer_at(where, key, v, 0, 9007199254740992.0));
    return std::to_string(c.seed);
  }
  if (key == "resolution") {
    int w = 0, h = 0;
    char x = 0, rest = 0;
    if (std::sscanf(v.Scalar().c_str(), "%d%c%d%c", &w, &x, &h, &rest) != 3 || x != 'x' || w < 1 || h < 1 ||
        w > 32767 || h > 32767) {
      where.fail(v, "key 'resolution' must be WIDTHxHEIGHT (1..32767 each), not '" + v.Scalar() + "'");
    }
    c.resolution = {w, h};
    return std::to_string(w) + "x" + std::to_string(h);
  }
  if (key == "efps") {
    c.efps = static_cast<int>(integer_at(where, key, v, 0, 15000));
    if (c.efps != 0 && c.efps < 100) where.fail(v, "key 'efps' must be 100..15000, or 0 (continuous timestamps)");
    return std::to_string(c.efps);
  }
  if (key == "lux") return canonical(c.lux = number(1e-3, 1e6));
  if (key == "texture") {
    // Absolute and canonical: the flight's id must not depend on how the spec was named.
    std::error_code ec;
    const fs::path given = fs::path(v.Scalar()).is_absolute() ? fs::path(v.Scalar()) : spec_dir / v.Scalar();
    const fs::path p = fs::weakly_canonical(fs::absolute(given, ec), ec);
    if (!fs::is_regular_file(p, ec) || !cv::haveImageReader(p.string())) {
      where.fail(v, "key 'texture': no image file " + given.string());
    }
    c.texture = p;
    return v.Scalar();  // as the spec names it; the flight's id takes the image's content
  }
  if (key == "texture_scale") return canonical(c.texture_metres_per_pixel = number(1e-4, 1e3));
  if (key == "buildings") return std::to_string(c.buildings = static_cast<int>(integer_at(where, key, v, 0, 1000)));
  if (key == "tilt_deg") return canonical(c.tilt_deg = number(0, 90));
  if (key == "fov_deg") return canonical(c.horizontal_fov_deg = number(1, 179));
  if (key == "step_px") return canonical(c.max_step_px = number(0.01, 4));
  if (key == "keyframe_px") return canonical(c.keyframe_px = number(0.01, 64));
  if (key == "band_stride") return std::to_string(c.band_stride = static_cast<int>(integer_at(where, key, v, 1, 64)));
  if (key == "gyro_bias_deg_s") return canonical(f.gyro_bias_deg_s = number(-100, 100));
  if (key == "time_offset_ms") return canonical(f.time_offset_ms = number(-1e6, 1e6));
  if (key == "telemetry_dropout_s") return canonical(f.telemetry_dropout_s = number(0, 3600));
  if (key == "imu_dropout_s") return canonical(f.imu_dropout_s = number(0, 3600));
  if (key == "airspeed_error_m_s") return canonical(f.airspeed_error_m_s = number(-100, 100));
  if (key == "ground_velocity") {
    f.ground_velocity = integer_at(where, key, v, 0, 1) != 0;
    return std::string(f.ground_velocity ? "1" : "0");
  }
  static const char* const known[] = {"group",
                                      "scenario",
                                      "duration",
                                      "start",
                                      "seed",
                                      "resolution",
                                      "efps",
                                      "sensitivity",
                                      "lux",
                                      "texture",
                                      "texture_scale",
                                      "buildings",
                                      "tilt_deg",
                                      "fov_deg",
                                      "distortion_k1",
                                      "wind_n",
                                      "wind_e",
                                      "aoa_deg",
                                      "sideslip_deg",
                                      "turn_coordination",
                                      "gust",
                                      "step_px",
                                      "keyframe_px",
                                      "gyro_bias_deg_s",
                                      "time_offset_ms",
                                      "telemetry_dropout_s",
                                      "imu_dropout_s",
                                      "airspeed_error_m_s",
                                      "ground_velocity",
                                      "interpolation",
                                      "sensor_start",
                                      "band_stride",
                                      "densify"};
  std::string list;
  for (const char* k : known) list.append(list.empty() ? "" : ", ").append(k);
  where.fail(v, "unknown flight key '" + key + "' (known: " + list + ")");
}

}  // namespace study_detail

StudySpec read_study_spec(const fs::path& path, const std::string& expected_hash) {
  StudySpec spec;
  spec.path = path;
  const std::string file = path.string();
  const Where where{file};
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throw InputError(file, "cannot open: no such file");
  YAML::Node root;
  try {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InputError(file, "cannot open");
    const std::string text{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
    // Before the YAML: a spec edited into another valid one must not run under its study's
    // hashes, and one edited into an invalid one is still a changed spec.
    spec.hash = study_detail::content_id(text);
    if (!expected_hash.empty() && spec.hash != expected_hash) {
      throw InputError(file, "changed since its study read it (content hash " + spec.hash + ", the study's " +
                                 expected_hash + "): this job runs nothing; run the study again");
    }
    // yaml-cpp's Load reads the first document and drops the rest without a word: a spec
    // pasted after another would run as the first alone.
    std::istringstream events(text);
    YAML::Parser parser(events);
    DocumentCounter counter;
    while (counter.documents < 2 && parser.HandleNextDocument(counter)) {}
    if (counter.documents > 1) {
      throw InputError(file, counter.second.line + 1, counter.second.column + 1,
                       "a second YAML document ('---') begins here: a study spec is one document");
    }
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    if (e.mark.is_null()) throw InputError(file, "not a valid YAML study spec: " + e.msg);
    throw InputError(file, e.mark.line + 1, e.mark.column + 1, "not a valid YAML study spec: " + e.msg);
  }
  if (!root.IsMap()) where.fail(root, "a study spec must be a block of keys: name, min_gt_m, flights, variants");
  if (walked_nodes(where, root, 100'000) > 100'000) {
    where.fail(root, "a study spec of over 100,000 values (YAML aliases used over and over?)");
  }
  YAML::Node flights, variants;
  bool have_flights = false;
  for (const auto& [key, value] : entries(where, root, "a study spec")) {
    if (key == "name") {
      if (!value.IsScalar()) where.fail(value, "key 'name' must be a text");
      check_name(where, value, "key 'name'", value.Scalar());
      spec.name = value.Scalar();
    } else if (key == "min_gt_m") {
      spec.min_gt_m = number_at(where, key, value, 0, 1e5);
    } else if (key == "flights") {
      flights = value;
      have_flights = true;
    } else if (key == "variants") {
      variants = value;
    } else {
      where.fail(value, "unknown key '" + key + "' (known: name, min_gt_m, flights, variants)");
    }
  }
  if (spec.name.empty()) spec.name = path.stem().string();
  if (!have_flights || flights.IsNull()) where.fail(root, "missing key 'flights' (the simulated flights)");

  // The flight grid: every key's values, the first key varying slowest. A list of blocks is
  // a suite: one grid per block, each named by its `group`.
  const fs::path spec_dir = path.parent_path();
  std::vector<YAML::Node> blocks;
  const bool suite = flights.IsSequence();
  if (suite) {
    if (flights.size() == 0) where.fail(flights, "key 'flights' is an empty list: give at least one group");
    for (const auto& b : flights) blocks.push_back(b);
    spec.flight_keys.push_back("group");
    spec.swept_keys.push_back("group");
    spec.suite = true;
  } else {
    blocks.push_back(flights);
  }
  std::set<std::string> groups;
  double size = 0;
  for (const YAML::Node& block : blocks) {
    FlightGrid grid;
    for (const auto& [key, value] : entries(where, block, suite ? "a group of flights" : "flights")) {
      grid.emplace_back(key, values_of(where, key, value));
      if (suite) {
        if (key == "group") {
          if (grid.back().second.size() != 1) where.fail(value, "key 'group' names one group: a single value");
          const std::string name = grid.back().second[0].Scalar();
          check_name(where, grid.back().second[0], "key 'group'", name);
          if (!groups.insert(name).second) where.fail(value, "group '" + name + "' given twice");
          continue;
        }
        if (std::find(spec.flight_keys.begin(), spec.flight_keys.end(), key) == spec.flight_keys.end())
          spec.flight_keys.push_back(key);
        // A list inside a group splits its summary row, as in a grid.
        if (grid.back().second.size() > 1 && key != "seed" &&
            std::find(spec.swept_keys.begin(), spec.swept_keys.end(), key) == spec.swept_keys.end())
          spec.swept_keys.push_back(key);
      } else {
        spec.flight_keys.push_back(key);
        if (grid.back().second.size() > 1) spec.swept_keys.push_back(key);
      }
    }
    if (suite && std::none_of(grid.begin(), grid.end(), [](const auto& g) { return g.first == "group"; })) {
      where.fail(block, "each group of flights needs a key 'group' naming it");
    }
    double block_size = 1;
    for (const auto& [key, values] : grid) block_size *= static_cast<double>(values.size());
    size += block_size;
    if (size > 100'000) where.fail(flights, "the flight grid has over 100,000 flights");
    add_flights(where, spec_dir, block, grid, spec);
  }

  // Every flight's parameters in the spec's key order; a key its group does not give is empty.
  for (StudyFlight& flight : spec.flights) {
    std::vector<std::pair<std::string, std::string>> params;
    for (const std::string& key : spec.flight_keys) {
      const auto given =
          std::find_if(flight.params.begin(), flight.params.end(), [&](const auto& p) { return p.first == key; });
      params.emplace_back(key, given == flight.params.end() ? std::string() : given->second);
    }
    flight.params = std::move(params);
  }

  if (!variants || variants.IsNull()) {
    add_variants(where, "default", YAML::Node(), spec);
  } else {
    const auto list = entries(where, variants, "variants");
    if (list.empty()) where.fail(variants, "key 'variants' is empty: give at least one (default: {})");
    for (const auto& [name, node] : list) {
      check_name(where, node, "a variant's name", name);
      add_variants(where, name, node, spec);
    }
  }
  std::set<std::string> ids;
  for (const StudyVariant& v : spec.variants) {
    if (!ids.insert(v.id).second) where.fail(variants, "variant '" + v.name + "' repeats another's settings");
  }
  std::set<std::string> flight_ids;
  for (const StudyFlight& f : spec.flights) {
    if (!flight_ids.insert(f.id).second) where.fail(flights, "two flights of the grid have the same settings");
  }
  return spec;
}

}  // namespace evalt
