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
#include "text_input.hpp"

namespace evalt {
namespace {

using io_detail::LineSource;

/// A CSV file whose header names its columns; rows are read one at a time.
class HeaderedCsv {
public:
  static constexpr std::size_t absent = std::numeric_limits<std::size_t>::max();

  HeaderedCsv(const std::filesystem::path& path, std::span<const std::string_view> required,
              std::span<const std::string_view> optional)
      : lines_(path) {
    std::string_view line;
    bool have_header = false;
    while (lines_.next(line)) {
      if (lines_.line_number() == 1 && line.starts_with("\xEF\xBB\xBF")) line.remove_prefix(3);
      if (io_detail::is_blank_or_comment(line)) continue;
      have_header = true;
      break;
    }
    std::string expected;
    for (const auto name : required) {
      if (!expected.empty()) expected += ',';
      expected += name;
    }
    if (!have_header) throw InputError(lines_.name(), "empty file: expected a header '" + expected + "'");
    std::vector<std::string_view> names;
    io_detail::split_commas(line, names);
    header_width_ = names.size();
    auto find = [&](std::string_view name) {
      const auto it = std::find(names.begin(), names.end(), name);
      return it == names.end() ? absent : static_cast<std::size_t>(it - names.begin());
    };
    for (const auto name : required) {
      const std::size_t index = find(name);
      if (index == absent) {
        lines_.fail("header lacks column '" + std::string(name) + "' (expected '" + expected + "')");
      }
      required_.push_back(index);
    }
    for (const auto name : optional) optional_.push_back(find(name));
  }

  /// Next data row; false at the end of the file.
  bool next() {
    std::string_view line;
    while (lines_.next(line)) {
      if (io_detail::is_blank_or_comment(line)) continue;
      io_detail::split_commas(line, fields_);
      if (fields_.size() < header_width_) {
        lines_.fail("row has " + std::to_string(fields_.size()) + " columns, the header " +
                    std::to_string(header_width_));
      }
      return true;
    }
    return false;
  }

  /// Microsecond timestamp in required column `i`; checks it does not go back in time.
  std::int64_t time_us(std::size_t i) {
    const std::string_view field = fields_[required_[i]];
    std::int64_t t = 0;
    const auto [end, ec] = std::from_chars(field.data(), field.data() + field.size(), t);
    if (ec != std::errc{} || end != field.data() + field.size() || field.empty()) {
      lines_.fail("bad timestamp '" + std::string(field) + "': expected integer microseconds");
    }
    if (t < last_t_) {
      lines_.fail("timestamp " + std::to_string(t) + " goes back in time (previous " + std::to_string(last_t_) + ")");
    }
    last_t_ = t;
    return t;
  }

  double number(std::size_t i, std::string_view name) {
    const auto value = parse_number(fields_[required_[i]], name);
    if (!value) lines_.fail("empty value in column '" + std::string(name) + "'");
    return *value;
  }

  std::optional<double> optional_number(std::size_t i, std::string_view name) {
    if (optional_[i] == absent) return std::nullopt;
    return parse_number(fields_[optional_[i]], name);
  }

  std::string_view optional_text(std::size_t i) const {
    return optional_[i] == absent ? std::string_view{} : fields_[optional_[i]];
  }

private:
  std::optional<double> parse_number(std::string_view field, std::string_view name) {
    if (field.empty()) return std::nullopt;
    if (field.front() == '+') field.remove_prefix(1);
    double value = 0;
    const auto [end, ec] = std::from_chars(field.data(), field.data() + field.size(), value);
    if (ec != std::errc{} || end != field.data() + field.size() || !std::isfinite(value)) {
      lines_.fail("bad value '" + std::string(field) + "' in column '" + std::string(name) +
                  "': expected a finite number");
    }
    return value;
  }

  LineSource lines_;
  std::vector<std::size_t> required_;
  std::vector<std::size_t> optional_;
  std::vector<std::string_view> fields_;
  std::size_t header_width_ = 0;
  std::int64_t last_t_ = std::numeric_limits<std::int64_t>::min();
};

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
  HeaderedCsv csv(path, cols, {});
  std::vector<ImuSample> out;
  while (csv.next()) {
    ImuSample s;
    s.t = csv.time_us(0);
    s.gx = csv.number(1, cols[1]);
    s.gy = csv.number(2, cols[2]);
    s.gz = csv.number(3, cols[3]);
    s.ax = csv.number(4, cols[4]);
    s.ay = csv.number(5, cols[5]);
    s.az = csv.number(6, cols[6]);
    out.push_back(s);
  }
  return out;
}

std::vector<TelemetrySample> read_telemetry_csv(const std::filesystem::path& path) {
  static constexpr std::string_view cols[] = {"t", "airspeed", "roll", "pitch"};
  static constexpr std::string_view optional_cols[] = {"yaw", "groundspeed"};
  HeaderedCsv csv(path, cols, optional_cols);
  std::vector<TelemetrySample> out;
  while (csv.next()) {
    TelemetrySample s;
    s.t = csv.time_us(0);
    s.airspeed = csv.number(1, cols[1]);
    s.roll = csv.number(2, cols[2]);
    s.pitch = csv.number(3, cols[3]);
    s.yaw = csv.optional_number(0, optional_cols[0]);
    s.groundspeed = csv.optional_number(1, optional_cols[1]);
    out.push_back(s);
  }
  return out;
}

std::vector<GroundTruthSample> read_ground_truth_csv(const std::filesystem::path& path) {
  static constexpr std::string_view cols[] = {"t", "altitude"};
  static constexpr std::string_view optional_cols[] = {"phase"};
  HeaderedCsv csv(path, cols, optional_cols);
  std::vector<GroundTruthSample> out;
  while (csv.next()) {
    GroundTruthSample s;
    s.t = csv.time_us(0);
    s.altitude = csv.number(1, cols[1]);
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
  const bool gs =
      std::any_of(samples.begin(), samples.end(), [](const auto& s) { return s.groundspeed.has_value(); });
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
  const bool phase =
      std::any_of(samples.begin(), samples.end(), [](const auto& s) { return !s.phase.empty(); });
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
