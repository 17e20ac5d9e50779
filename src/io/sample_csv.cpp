#include "evalt/io/sample_csv.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <string_view>

#include "evalt/core/atomic_file.hpp"
#include "evalt/core/error.hpp"
#include "evalt/io/headered_csv.hpp"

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

std::vector<ImuSample> read_imu_csv(const std::filesystem::path& path) {
  static constexpr std::string_view cols[] = {"t", "gx", "gy", "gz", "ax", "ay", "az"};
  HeaderedCsvReader csv(path, cols, {});
  std::vector<ImuSample> out;
  while (csv.next()) {
    ImuSample s;
    s.t = csv.time_us(0);
    s.gx = csv.number(1);
    s.gy = csv.number(2);
    s.gz = csv.number(3);
    s.ax = csv.number(4);
    s.ay = csv.number(5);
    s.az = csv.number(6);
    out.push_back(s);
  }
  return out;
}

std::vector<TelemetrySample> read_telemetry_csv(const std::filesystem::path& path) {
  static constexpr std::string_view cols[] = {"t", "airspeed", "roll", "pitch"};
  static constexpr std::string_view optional_cols[] = {"yaw", "groundspeed"};
  HeaderedCsvReader csv(path, cols, optional_cols);
  std::vector<TelemetrySample> out;
  while (csv.next()) {
    TelemetrySample s;
    s.t = csv.time_us(0);
    s.airspeed = csv.number(1);
    s.roll = csv.number(2);
    s.pitch = csv.number(3);
    s.yaw = csv.optional_number(0);
    s.groundspeed = csv.optional_number(1);
    out.push_back(s);
  }
  return out;
}

std::vector<GroundTruthSample> read_ground_truth_csv(const std::filesystem::path& path) {
  static constexpr std::string_view cols[] = {"t", "altitude"};
  static constexpr std::string_view optional_cols[] = {"phase"};
  HeaderedCsvReader csv(path, cols, optional_cols);
  std::vector<GroundTruthSample> out;
  while (csv.next()) {
    GroundTruthSample s;
    s.t = csv.time_us(0);
    s.altitude = csv.number(1);
    s.phase = std::string(csv.optional_text(0));
    out.push_back(std::move(s));
  }
  return out;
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
  std::string text = "t,airspeed,roll,pitch";
  if (yaw || gs) text += ",yaw,groundspeed";
  text += '\n';
  for (const auto& s : samples) {
    if (yaw || gs) {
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

}  // namespace evalt
