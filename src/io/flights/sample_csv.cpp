#include "evalt/io/flights/sample_csv.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <string_view>

#include "evalt/core/atomic_file.hpp"
#include "evalt/core/error.hpp"
#include "evalt/io/text/headered_csv.hpp"

namespace evalt {
namespace {

/// Shortest text that reads back to the same double.
void append_number(std::string& out, double value) {
  char text[32];
  const auto result = std::to_chars(text, text + sizeof text, value);
  out.append(text, result.ptr);
}

void append_row(std::string& out, std::int64_t t, std::initializer_list<std::optional<double>> values) {
  out += std::to_string(t);
  for (const auto& v : values) {
    out += ',';
    if (v) append_number(out, *v);
  }
  out += '\n';
}

}  // namespace

namespace {

constexpr std::string_view imu_columns[] = {"t", "gx", "gy", "gz", "ax", "ay", "az"};
constexpr std::string_view telemetry_columns[] = {"t", "airspeed", "roll", "pitch"};
constexpr std::string_view telemetry_optional_columns[] = {"yaw", "groundspeed", "vn", "ve", "vd"};
constexpr std::string_view truth_columns[] = {"t", "altitude"};
constexpr std::string_view truth_optional_columns[] = {"phase"};

HeaderedCsvReader open_csv(const std::filesystem::path& path, ImuSample*) { return {path, imu_columns}; }
HeaderedCsvReader open_csv(const std::filesystem::path& path, TelemetrySample*) {
  return {path, telemetry_columns, telemetry_optional_columns};
}
HeaderedCsvReader open_csv(const std::filesystem::path& path, GroundTruthSample*) {
  return {path, truth_columns, truth_optional_columns};
}

void parse_row(HeaderedCsvReader& csv, ImuSample& s) {
  s.gx = csv.number(1);
  s.gy = csv.number(2);
  s.gz = csv.number(3);
  s.ax = csv.number(4);
  s.ay = csv.number(5);
  s.az = csv.number(6);
}
void parse_row(HeaderedCsvReader& csv, TelemetrySample& s) {
  s.airspeed = csv.number(1);
  s.roll = csv.number(2);
  s.pitch = csv.number(3);
  s.yaw = csv.optional_number(0);
  s.groundspeed = csv.optional_number(1);
  s.vn = csv.optional_number(2);
  s.ve = csv.optional_number(3);
  s.vd = csv.optional_number(4);
}
void parse_row(HeaderedCsvReader& csv, GroundTruthSample& s) {
  s.altitude = csv.number(1);
  s.phase.assign(csv.optional_text(0));
}

}  // namespace

template <class Sample>
SampleCsvReader<Sample>::SampleCsvReader(const std::filesystem::path& path, ClockMap clock)
    : csv_(open_csv(path, static_cast<Sample*>(nullptr))), clock_(clock) {}

template <class Sample>
const Sample* SampleCsvReader<Sample>::next() {
  if (!csv_.next()) return nullptr;
  const std::int64_t t = csv_.time_us(0);
  constexpr std::int64_t max_gap = SampleLimits::max_gap_us;
  if (last_t_ && *last_t_ < std::numeric_limits<std::int64_t>::max() - max_gap && t > *last_t_ + max_gap) {
    const double gap_s = (static_cast<double>(t) - static_cast<double>(*last_t_)) * 1e-6;
    csv_.fail("timestamp " + std::to_string(t) + " us is " + number_text(gap_s) +
              " s after the previous row's: a damaged timestamp (samples of one flight are at most a day apart)");
  }
  last_t_ = t;
  sample_.t = clock_(t);
  parse_row(csv_, sample_);
  if (const std::string why = implausible(sample_); !why.empty()) csv_.fail(why);
  return &sample_;
}

template class SampleCsvReader<ImuSample>;
template class SampleCsvReader<TelemetrySample>;
template class SampleCsvReader<GroundTruthSample>;

std::vector<ImuSample> read_imu_csv(const std::filesystem::path& path) {
  SampleCsvReader<ImuSample> csv(path);
  return read_all(csv);
}

std::vector<TelemetrySample> read_telemetry_csv(const std::filesystem::path& path) {
  SampleCsvReader<TelemetrySample> csv(path);
  return read_all(csv);
}

std::vector<GroundTruthSample> read_ground_truth_csv(const std::filesystem::path& path) {
  SampleCsvReader<GroundTruthSample> csv(path);
  return read_all(csv);
}

void write_imu_csv(const std::filesystem::path& path, std::span<const ImuSample> samples) {
  std::string text = "t,gx,gy,gz,ax,ay,az\n";
  for (const auto& s : samples) append_row(text, s.t, {s.gx, s.gy, s.gz, s.ax, s.ay, s.az});
  AtomicOutputFile file(path);
  file.write(text);
  file.commit();
}

void write_telemetry_csv(const std::filesystem::path& path, std::span<const TelemetrySample> samples) {
  const bool yaw = std::any_of(samples.begin(), samples.end(), [](const auto& s) { return s.yaw.has_value(); });
  const bool gs = std::any_of(samples.begin(), samples.end(), [](const auto& s) { return s.groundspeed.has_value(); });
  const bool v = std::any_of(samples.begin(), samples.end(), [](const auto& s) { return s.vn || s.ve || s.vd; });
  std::string text = "t,airspeed,roll,pitch";
  if (yaw || gs || v) text += ",yaw,groundspeed";
  if (v) text += ",vn,ve,vd";
  text += '\n';
  for (const auto& s : samples) {
    if (v) {
      append_row(text, s.t, {s.airspeed, s.roll, s.pitch, s.yaw, s.groundspeed, s.vn, s.ve, s.vd});
    } else if (yaw || gs) {
      append_row(text, s.t, {s.airspeed, s.roll, s.pitch, s.yaw, s.groundspeed});
    } else {
      append_row(text, s.t, {s.airspeed, s.roll, s.pitch});
    }
  }
  AtomicOutputFile file(path);
  file.write(text);
  file.commit();
}

void write_ground_truth_csv(const std::filesystem::path& path, std::span<const GroundTruthSample> samples) {
  const bool phase = std::any_of(samples.begin(), samples.end(), [](const auto& s) { return !s.phase.empty(); });
  std::string text = phase ? "t,altitude,phase\n" : "t,altitude\n";
  for (const auto& s : samples) {
    text += std::to_string(s.t);
    text += ',';
    append_number(text, s.altitude);
    if (phase) (text += ',') += s.phase;
    text += '\n';
  }
  AtomicOutputFile file(path);
  file.write(text);
  file.commit();
}

void write_pose_csv(const std::filesystem::path& path, std::span<const PoseSample> samples) {
  std::string text = "t,px,py,pz,qx,qy,qz,qw\n";
  for (const auto& s : samples) append_row(text, s.t, {s.px, s.py, s.pz, s.qx, s.qy, s.qz, s.qw});
  AtomicOutputFile file(path);
  file.write(text);
  file.commit();
}

}  // namespace evalt
