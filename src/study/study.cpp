#include "evalt/study/study.hpp"

#include <algorithm>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <map>
#include <numbers>
#include <optional>
#include <set>
#include <sstream>
#include <system_error>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <yaml-cpp/yaml.h>

#include "evalt/core/atomic_file.hpp"
#include "evalt/core/error.hpp"
#include "evalt/evaluation/flight_run.hpp"
#include "evalt/evaluation/metrics.hpp"
#include "evalt/evaluation/plot.hpp"
#include "evalt/evaluation/report.hpp"
#include "evalt/io/flight_folder.hpp"
#include "evalt/io/sample_csv.hpp"

namespace evalt {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

/// FNV-1a, 64 bits, as 16 hex digits: a stable name for a cell's settings.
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

/// Where a spec node is, for messages.
struct Where {
  const std::string& file;
  [[noreturn]] void fail(const YAML::Node& at, const std::string& message) const {
    const YAML::Mark m = at.Mark();
    if (m.is_null()) throw InputError(file, message);
    throw InputError(file, m.line + 1, m.column + 1, message);
  }
};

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

/// The entries of a map node in the file's order, refusing a repeated key.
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

std::string canonical(double x) {
  char out[40];
  std::snprintf(out, sizeof out, "%.17g", x);
  return out;
}

/// Sets one flight key of `flight` from `v`; returns the value's canonical text.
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
  } catch (const ConfigError& e) {
    where.fail(v, "key '" + key + "': " + e.what());
  }
  if (key == "duration") return canonical(c.duration_s = number(0, 3600));
  if (key == "group") return v.Scalar();  // a label: it changes nothing simulated
  if (key == "start") return canonical(c.start_s = number(0, 3600));
  if (key == "distortion_k1") return canonical(c.distortion[0] = number(-1, 1));
  if (key == "wind_n") return canonical(c.wind_ned[0] = number(-50, 50));
  if (key == "wind_e") return canonical(c.wind_ned[1] = number(-50, 50));
  if (key == "aoa_deg") return canonical(c.angle_of_attack_deg = number(-15, 15));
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
                                      "gust",
                                      "step_px",
                                      "keyframe_px",
                                      "gyro_bias_deg_s",
                                      "time_offset_ms",
                                      "telemetry_dropout_s",
                                      "imu_dropout_s",
                                      "airspeed_error_m_s",
                                      "interpolation",
                                      "band_stride"};
  std::string list;
  for (const char* k : known) list.append(list.empty() ? "" : ", ").append(k);
  where.fail(v, "unknown flight key '" + key + "' (known: " + list + ")");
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
  if (c.distortion[0] != 0) add("distortion_k1", canonical(c.distortion[0]));
  if (c.wind_ned[0] != 0) add("wind_n", canonical(c.wind_ned[0]));
  if (c.wind_ned[1] != 0) add("wind_e", canonical(c.wind_ned[1]));
  if (c.angle_of_attack_deg != 3) add("aoa_deg", canonical(c.angle_of_attack_deg));
  if (c.gust_mps != 0) add("gust", canonical(c.gust_mps));
  if (c.interpolation != sim::Interpolation::hermite)
    add("interpolation", std::string(sim::to_string(c.interpolation)));
  if (c.band_stride != 1) add("band_stride", std::to_string(c.band_stride));
  return s;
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
    // The truth floor decides the figures too: part of every result's identity.
    // The pipeline's version too: the same overrides mean another pipeline when a default changes.
    v.id = content_id("evalt-study-variant-1\npipeline=" + std::to_string(pipeline_version) +
                      "\nmin_gt_m=" + canonical(spec.min_gt_m) + "\n" + v.overrides);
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

/// A CSV field, quoted where it holds a comma, a quote or a line break (RFC 4180).
std::string csv_field(const std::string& text) {
  if (text.find_first_of(",\"\r\n") == std::string::npos) return text;
  std::string out = "\"";
  for (const char c : text) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

std::string json_cell(const Json& v) {
  if (v.is_null()) return "";
  if (v.is_string()) return v.get<std::string>();
  return v.dump();
}

/// The report's keys in results.csv: what a flight and variant give, then the timings, which
/// differ from machine to machine and run to run.
const char* const accuracy_keys[] = {"events_total", "duration_s", "slices",        "mean_meps", "peak_meps", "mre",
                                     "mae_m",        "rmse_m",     "p90_rel_error", "coverage",  "min_gt_m"};
// How far the output may be trusted: fresh or held, and how often the error is within 2 sigma.
const char* const honesty_keys[] = {"fresh_fraction", "held_fraction", "within_2sigma"};
const char* const timing_keys[] = {"realtime_fraction", "mean_process_ms"};

std::string percent(double x) {
  char out[32];
  std::snprintf(out, sizeof out, "%.2f", 100 * x);
  return out;
}

/// A percentage for the summary, "-" where there is none.
std::string percent_or_dash(double x) { return std::isnan(x) ? std::string("-") : percent(x); }

/// One flight run by one variant, as the summary sees it.
struct StudyRow {
  std::size_t variant;
  const StudyFlight* flight;
  double mre, mre_raw, coverage, within_2sigma;  // NaN: no estimate
};

/// A suite's verdict per variant over all its flights: the median and the worst flight, the
/// flights the output filter made worse than its input, and how often the error was within
/// 2 sigma.
std::string suite_summary(const StudySpec& spec, const std::vector<StudyRow>& rows) {
  std::string md =
      "\n## The suite as a whole\n\nPer variant over every flight. Worse than raw: flights whose output MRE "
      "exceeds their raw MRE. Within 2 sigma: the mean over the flights of the fraction of slices whose error was "
      "at most twice the printed sigma.\n\n| variant | flights | estimated | MRE median | MRE worst | worst "
      "flight | raw MRE median | raw MRE worst | worse than raw | coverage lowest | within 2 sigma |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|\n";
  const auto median = [](std::vector<double> v) {
    if (v.empty()) return std::nan("");
    std::sort(v.begin(), v.end());
    const std::size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
  };
  for (std::size_t vi = 0; vi < spec.variants.size(); ++vi) {
    std::vector<double> mre, raw, coverage, within;
    std::int64_t flights = 0, worse = 0;
    double worst = -1;
    std::string worst_flight = "-";
    for (const StudyRow& r : rows) {
      if (r.variant != vi) continue;
      ++flights;
      if (std::isfinite(r.mre)) mre.push_back(r.mre);
      if (std::isfinite(r.mre_raw)) raw.push_back(r.mre_raw);
      if (std::isfinite(r.coverage)) coverage.push_back(r.coverage);
      if (std::isfinite(r.within_2sigma)) within.push_back(r.within_2sigma);
      if (std::isfinite(r.mre) && std::isfinite(r.mre_raw) && r.mre > r.mre_raw) ++worse;
      if (std::isfinite(r.mre) && r.mre > worst) {
        worst = r.mre;
        worst_flight.clear();
        for (const auto& [k, v] : r.flight->params) {
          const bool swept = std::find(spec.swept_keys.begin(), spec.swept_keys.end(), k) != spec.swept_keys.end();
          if (v.empty() || !(swept || k == "seed")) continue;
          worst_flight.append(worst_flight.empty() ? "" : ", ").append(k == "group" ? v : k + " " + v);
        }
      }
    }
    double within_mean = std::nan("");
    if (!within.empty()) {
      within_mean = 0;
      for (const double w : within) within_mean += w / static_cast<double>(within.size());
    }
    md += "| " + spec.variants[vi].name + " | " + std::to_string(flights) + " | " + std::to_string(mre.size()) + " | " +
          percent_or_dash(median(mre)) + " | " + percent_or_dash(mre.empty() ? std::nan("") : worst) + " | " +
          worst_flight + " | " + percent_or_dash(median(raw)) + " | " +
          percent_or_dash(raw.empty() ? std::nan("") : *std::max_element(raw.begin(), raw.end())) + " | " +
          std::to_string(worse) + " | " +
          percent_or_dash(coverage.empty() ? std::nan("") : *std::min_element(coverage.begin(), coverage.end())) +
          " | " + percent_or_dash(within_mean) + " |\n";
  }
  return md;
}

}  // namespace

void apply_faults(FlightLogs& logs, const StudyFaults& faults) {
  const double bias = faults.gyro_bias_deg_s * std::numbers::pi / 180;
  for (ImuSample& s : logs.imu) s.gx += bias, s.gy += bias, s.gz += bias;
  for (TelemetrySample& s : logs.telemetry) s.airspeed += faults.airspeed_error_m_s;
  const auto drop = [](auto& samples, double seconds) {
    if (samples.empty() || seconds <= 0) return;
    const std::int64_t mid = samples.front().t + (samples.back().t - samples.front().t) / 2;
    const auto half = static_cast<std::int64_t>(std::llround(seconds * 0.5e6));
    std::erase_if(samples, [&](const auto& s) { return s.t >= mid - half && s.t < mid + half; });
  };
  drop(logs.telemetry, faults.telemetry_dropout_s);
  drop(logs.imu, faults.imu_dropout_s);
  const auto offset = static_cast<std::int64_t>(std::llround(faults.time_offset_ms * 1e3));
  shift_times(logs.imu, offset);
  shift_times(logs.telemetry, offset);
}

StudySpec read_study_spec(const fs::path& path) {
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
    root = YAML::Load(in);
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
    std::vector<std::pair<std::string, std::vector<YAML::Node>>> grid;
    for (const auto& [key, value] : entries(where, block, suite ? "a group of flights" : "flights")) {
      grid.emplace_back(key, values_of(where, key, value));
      if (suite) {
        if (key == "group") {
          if (grid.back().second.size() != 1) where.fail(value, "key 'group' names one group: a single value");
          const std::string name = grid.back().second[0].Scalar();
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
      flight.id = content_id(flight_identity(flight));
      spec.flights.push_back(std::move(flight));
      std::size_t i = grid.size();
      while (i > 0 && ++pick[i - 1] == grid[i - 1].second.size()) pick[--i] = 0;
      if (i == 0) break;
    }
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
    for (const auto& [name, node] : list) add_variants(where, name, node, spec);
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

fs::path study_result_path(const fs::path& out, const StudyFlight& flight, const StudyVariant& variant) {
  return out / "cells" / flight.id / (variant.id + ".json");
}

bool study_flight_done(const StudySpec& spec, const fs::path& out, const StudyFlight& flight) {
  std::error_code ec;
  return std::all_of(spec.variants.begin(), spec.variants.end(),
                     [&](const StudyVariant& v) { return fs::is_regular_file(study_result_path(out, flight, v), ec); });
}

void run_study_flight(const StudySpec& spec, const fs::path& out, const StudyFlight& flight,
                      const std::function<void(const StudyVariant&)>& progress) {
  if (study_flight_done(spec, out, flight)) return;
  const fs::path cell = out / "cells" / flight.id;
  const fs::path scratch = cell / "flight";
  std::error_code ec;
  fs::remove_all(scratch, ec);  // a killed run's half-written flight
  fs::create_directories(cell, ec);
  if (ec) throw InputError(cell.string(), "cannot create the folder: " + ec.message());
  // A failed flight leaves no simulated flight behind.
  struct Scratch {
    const fs::path& path;
    ~Scratch() {
      std::error_code ignored;
      fs::remove_all(path, ignored);
    }
  } remove_at_exit{scratch};
  {
    sim::FlightSimulator simulator(flight.simulator);
    FlightLogs logs = simulator.logs();
    apply_faults(logs, flight.faults);
    write_flight_folder(scratch, simulator.camera(), simulator, logs);
  }
  const std::vector<GroundTruthSample> truth = read_ground_truth_csv(scratch / "rtk.csv");
  Json params = Json::object();
  for (const auto& [k, v] : flight.params) params[k] = v;
  for (const StudyVariant& variant : spec.variants) {
    const fs::path result = study_result_path(out, flight, variant);
    if (fs::is_regular_file(result, ec)) continue;
    if (progress) progress(variant);
    RecordedFlight recorded = read_flight_folder(scratch);
    FlightRunOptions options;
    options.keep_trace = true;
    options.min_gt_m = spec.min_gt_m;
    const FlightRun run = run_flight(recorded.camera, *recorded.events, recorded.sensors(), variant.config, options);
    std::vector<TraceRow> raw = run.trace;
    for (TraceRow& r : raw) r.altitude_m = r.altitude_raw_m;
    const ErrorMetrics raw_error = evaluate(raw, truth, spec.min_gt_m).error;
    Json j = Json::object();
    j["flight_id"] = flight.id;
    j["flight"] = params;
    j["variant"] = variant.name;
    j["variant_id"] = variant.id;
    j["overrides"] = variant.overrides;
    j["report"] = Json::parse(report_json(run.metrics, settings_json(run.config)));
    j["mre_raw"] = raw_error.estimated > 0 ? Json(raw_error.mre) : Json(nullptr);
    j["coverage_raw"] = raw_error.eligible > 0 ? Json(raw_error.coverage) : Json(nullptr);
    AtomicOutputFile f(result);
    f.write(j.dump(2));
    f.write("\n");
    f.commit();
  }
}

StudyCollection write_study_outputs(const StudySpec& spec, const fs::path& out) {
  StudyCollection got;
  std::string csv = "flight";
  for (const auto& k : spec.flight_keys) csv.append(",").append(k);
  csv.append(",variant");
  for (const char* k : accuracy_keys) csv.append(",").append(k);
  csv.append(",mre_raw,coverage_raw");
  for (const char* k : honesty_keys) csv.append(",").append(k);
  for (const char* k : timing_keys) csv.append(",").append(k);
  csv.append("\n");

  // A row per result; the summary and the figures are drawn from them.
  using Row = StudyRow;
  std::vector<Row> rows;
  const double nan = std::nan("");
  const auto number = [&](const Json& j, const char* key) {
    const Json v = j.value(key, Json(nullptr));
    return v.is_number() ? v.get<double>() : nan;
  };
  for (const StudyFlight& flight : spec.flights) {
    for (std::size_t vi = 0; vi < spec.variants.size(); ++vi) {
      const StudyVariant& variant = spec.variants[vi];
      const fs::path path = study_result_path(out, flight, variant);
      std::ifstream in(path, std::ios::binary);
      if (!in) {
        ++got.missing;
        continue;
      }
      Json j;
      try {
        j = Json::parse(in);
      } catch (const Json::exception& e) {
        throw InputError(path.string(), std::string("not a study result: ") + e.what());
      }
      ++got.rows;
      csv.append(flight.id);
      for (const auto& [k, v] : flight.params) csv.append(",").append(csv_field(v));
      csv.append(",").append(csv_field(variant.name));
      const Json& report = j.at("report");
      for (const char* k : accuracy_keys) csv.append(",").append(json_cell(report.value(k, Json(nullptr))));
      csv.append(",").append(json_cell(j.value("mre_raw", Json(nullptr))));
      csv.append(",").append(json_cell(j.value("coverage_raw", Json(nullptr))));
      for (const char* k : honesty_keys) csv.append(",").append(json_cell(report.value(k, Json(nullptr))));
      for (const char* k : timing_keys) csv.append(",").append(json_cell(report.value(k, Json(nullptr))));
      csv.append("\n");
      rows.push_back({vi, &flight, number(report, "mre"), number(j, "mre_raw"), number(report, "coverage"),
                      number(report, "within_2sigma")});
    }
  }
  {
    AtomicOutputFile f(out / "results.csv");
    f.write(csv);
    f.commit();
  }

  // Per variant and value of the swept keys but the seed: the flights' figures, variant by
  // variant, each in the grid's order.
  struct Group {
    std::vector<double> mre, mre_raw, coverage;
    std::int64_t flights = 0;
  };
  std::map<std::pair<std::size_t, std::string>, Group> groups;
  std::vector<std::pair<std::size_t, std::string>> order;
  for (const Row& r : rows) {
    std::string swept;
    for (const auto& [k, v] : r.flight->params) {
      if (k != "seed" && std::find(spec.swept_keys.begin(), spec.swept_keys.end(), k) != spec.swept_keys.end()) {
        swept.append(" | ").append(v);
      }
    }
    const auto key = std::make_pair(r.variant, swept);
    if (!groups.count(key)) order.push_back(key);
    Group& g = groups[key];
    ++g.flights;
    for (const auto& [value, list] : {std::pair{r.mre, &g.mre}, {r.mre_raw, &g.mre_raw}, {r.coverage, &g.coverage}}) {
      if (std::isfinite(value)) list->push_back(value);
    }
  }
  std::stable_sort(order.begin(), order.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::string md = "# Study: " + spec.name + "\n\n";
  md += std::to_string(spec.flights.size()) + " flights x " + std::to_string(spec.variants.size()) +
        " variants; MRE in %, over the flights of each row (seeds";
  md += got.missing > 0 ? ("; " + std::to_string(got.missing) + " results missing)") : ")";
  md += ". Raw: before the output filter. Worst: the largest MRE of the row's flights.\n\n| variant |";
  for (const auto& k : spec.swept_keys) {
    if (k != "seed") md.append(" ").append(k).append(" |");
  }
  md += " flights | estimated | MRE mean | MRE sd | MRE worst | raw MRE mean | raw MRE worst | coverage mean |\n|---|";
  for (const auto& k : spec.swept_keys) {
    if (k != "seed") md += "---|";
  }
  md += "---|---|---|---|---|---|---|---|\n";
  const auto mean = [](const std::vector<double>& v) {
    double s = 0;
    for (const double x : v) s += x;
    return v.empty() ? std::nan("") : s / static_cast<double>(v.size());
  };
  const auto sd = [&](const std::vector<double>& v) {
    if (v.size() < 2) return 0.0;
    const double m = mean(v);
    double s = 0;
    for (const double x : v) s += (x - m) * (x - m);
    return std::sqrt(s / static_cast<double>(v.size() - 1));
  };
  const auto worst = [](const std::vector<double>& v) {
    return v.empty() ? std::nan("") : *std::max_element(v.begin(), v.end());
  };
  for (const auto& key : order) {
    const Group& g = groups[key];
    md += "| " + spec.variants[key.first].name + key.second + " | " + std::to_string(g.flights) + " | " +
          std::to_string(g.mre.size()) + " | " + percent_or_dash(mean(g.mre)) + " | " +
          (g.mre.empty() ? "-" : percent(sd(g.mre))) + " | " + percent_or_dash(worst(g.mre)) + " | " +
          percent_or_dash(mean(g.mre_raw)) + " | " + percent_or_dash(worst(g.mre_raw)) + " | " +
          percent_or_dash(mean(g.coverage)) + " |\n";
  }
  if (spec.suite) md += suite_summary(spec, rows);
  // A figure per swept key but the seed: MRE (filtered, and raw beside it) against its values,
  // a line per variant and value of the other swept keys, mean and sd over the seeds.
  for (const std::string& key : spec.swept_keys) {
    if (key == "seed" || (spec.suite && key != "group")) continue;  // a suite: one figure, by group
    const auto value_of = [&](const StudyFlight& f, const std::string& k) {
      for (const auto& [name, v] : f.params) {
        if (name == k) return v;
      }
      return std::string();
    };
    std::vector<std::string> xs;
    for (const StudyFlight& f : spec.flights) {
      const std::string v = value_of(f, key);
      if (std::find(xs.begin(), xs.end(), v) == xs.end()) xs.push_back(v);
    }
    std::vector<std::pair<std::size_t, std::string>> lines;  // variant, the other swept values
    std::map<std::pair<std::size_t, std::string>, std::vector<std::vector<double>>> mre, raw;
    for (const Row& r : rows) {
      // A suite's groups sweep keys of their own: a line per variant, over each group's flights.
      std::string others;
      for (const auto& k : spec.swept_keys) {
        if (k != key && k != "seed" && !spec.suite)
          others.append(others.empty() ? "" : ", ").append(k + " " + value_of(*r.flight, k));
      }
      const auto line = std::make_pair(r.variant, others);
      if (!mre.count(line)) {
        lines.push_back(line);
        mre[line].resize(xs.size());
        raw[line].resize(xs.size());
      }
      const auto x = static_cast<std::size_t>(std::find(xs.begin(), xs.end(), value_of(*r.flight, key)) - xs.begin());
      if (std::isfinite(r.mre)) mre[line][x].push_back(100 * r.mre);
      if (std::isfinite(r.mre_raw)) raw[line][x].push_back(100 * r.mre_raw);
    }
    std::stable_sort(lines.begin(), lines.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    std::vector<PlotSeries> series;
    for (const auto& line : lines) {
      const std::string name = spec.variants[line.first].name + (line.second.empty() ? "" : ", " + line.second);
      PlotSeries filtered{name, {}, {}, false}, unfiltered{name + " (raw)", {}, {}, true};
      for (std::size_t i = 0; i < xs.size(); ++i) {
        filtered.value.push_back(mean(mre[line][i]));
        filtered.spread.push_back(sd(mre[line][i]));
        unfiltered.value.push_back(mean(raw[line][i]));
        unfiltered.spread.push_back(sd(raw[line][i]));
      }
      series.push_back(std::move(filtered));
      // Variants that differ only after the raw estimate (the output filter) share their raw line.
      const auto same = [](const std::vector<double>& a, const std::vector<double>& b) {
        return std::equal(a.begin(), a.end(), b.begin(), b.end(),
                          [](double p, double q) { return p == q || (std::isnan(p) && std::isnan(q)); });
      };
      const bool drawn = std::any_of(series.begin(), series.end(), [&](const PlotSeries& s) {
        return s.dashed && same(s.value, unfiltered.value) && same(s.spread, unfiltered.spread);
      });
      if (!drawn) series.push_back(std::move(unfiltered));
    }
    write_series_plot(
        out / ("mre_" + key + ".png"), "study " + spec.name + ": MRE against " + key, key, xs,
        spec.suite ? "MRE [%], mean +- sd over the group's flights" : "MRE [%], mean +- sd over the seeds", series,
        !spec.suite);
  }
  {
    AtomicOutputFile f(out / "summary.md");
    f.write(md);
    f.commit();
  }
  return got;
}

}  // namespace evalt
