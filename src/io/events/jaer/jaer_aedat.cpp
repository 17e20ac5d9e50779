#include "evalt/io/events/jaer_aedat.hpp"

#include <cmath>
#include <cstring>
#include <numbers>

#include "io/binary_file.hpp"
#include "jaer_state.hpp"

namespace evalt {
namespace jaer {
namespace {

// MPU-6150 sensitivity per full-scale setting (its datasheet; jAER uses the same figures, but
// for 500 deg/s where it has 63.5 counts per deg/s instead of the datasheet's 65.5).
double gyro_counts_per_deg_s(int full_scale) {
  switch (full_scale) {
    case 250:
      return 131.0;
    case 500:
      return 65.5;
    case 1000:
      return 32.8;
    case 2000:
      return 16.4;
    default:
      break;
  }
  throw ConfigError("JaerAedatReader: gyro_full_scale_deg_s " + std::to_string(full_scale) +
                    " is not one of 250, 500, 1000, 2000");
}
double accel_counts_per_g(int full_scale) {
  switch (full_scale) {
    case 2:
      return 16384.0;
    case 4:
      return 8192.0;
    case 8:
      return 4096.0;
    case 16:
      return 2048.0;
    default:
      break;
  }
  throw ConfigError("JaerAedatReader: accel_full_scale_g " + std::to_string(full_scale) + " is not one of 2, 4, 8, 16");
}

constexpr double standard_g = 9.81;  // as the AEDAT4 reader: a 3.1 file and its DV conversion read alike

}  // namespace

void Pass::open(const std::filesystem::path& path) {
  if (config.reorder_tolerance_us < 0) throw ConfigError("JaerAedatReader: reorder_tolerance_us must be >= 0");
  if (config.batch_size < 1) throw ConfigError("JaerAedatReader: batch_size must be >= 1");
  if (config.resolution.width < 0 || config.resolution.height < 0 || config.resolution.width > 32768 ||
      config.resolution.height > 32768 || (config.resolution.width == 0) != (config.resolution.height == 0))
    throw ConfigError("JaerAedatReader: the resolution must be 1..32768 on both axes, or {0, 0}");
  gyro_rad_s_per_count = std::numbers::pi / 180.0 / gyro_counts_per_deg_s(config.gyro_full_scale_deg_s);
  accel_m_s2_per_count = standard_g / accel_counts_per_g(config.accel_full_scale_g);
  name = path.string();
  std::int64_t file_size = 0;
  std::FILE* file = io_detail::open_seekable(path, name, file_size);
  in.reset(file, file_size);
  header = read_header(in, name);
  const bool v2 = header.version == JaerAedatVersion::v2_0;
  const char* hint = " (give the chip or the resolution to read it)";
  if (v2) {
    device = header.chip_class;
    JaerChip chip = config.chip != JaerChip::from_file ? config.chip : chip_of_class(header.chip_class);
    if (chip == JaerChip::from_file) {
      // The address layout is the chip class's: only the DAVIS layout is known here.
      if (header.chip_class.empty())
        fail(header.end_offset, "the header names no chip (a '# AEChip:' line); give the chip (DAVIS240 or DAVIS346)");
      fail(header.chip_line_offset, "the AEChip class '" + shown(header.chip_class) +
                                        "' is not a DAVIS240 or DAVIS346, whose addresses are read here; give the "
                                        "chip if it is one");
    }
    size = size_of_chip(chip);
  } else {
    std::int64_t at = header.end_offset;
    if (!header.sources.empty()) {
      source_id = header.sources.front().id;
      device = header.sources.front().device;
      at = header.sources.front().line_offset;
    }
    size = config.chip != JaerChip::from_file ? size_of_chip(config.chip) : size_of_device(device);
    if (size.width == 0) size = header.declared_size;
    if (size.width == 0 || size.height == 0) {
      if (config.resolution.width == 0) {
        fail(at, header.sources.empty() ? std::string("the header has no '#Source' line naming the camera") + hint
                                        : "the source '" + shown(device) + "' is not a camera of known size" + hint);
      }
    }
  }
  if (config.resolution.width > 0) size = config.resolution;
  if (v2 && (size.width > 1024 || size.height > 512))
    throw ConfigError("JaerAedatReader: an AEDAT 2.0 DAVIS address holds x < 1024 and y < 512");
}

void Pass::decode(EventBuffer& batch) {
  if (ended) return;
  if (header.version == JaerAedatVersion::v2_0) {
    decode_v2(batch);
  } else {
    decode_v3(batch);
  }
}

std::int64_t Pass::ordered(std::int64_t t, std::int64_t& latest, std::int64_t at, const char* what) {
  if (t >= latest) return latest = t;
  const std::uint64_t behind = time_behind(latest, t);
  if (behind > static_cast<std::uint64_t>(config.reorder_tolerance_us)) {
    fail(at, std::string(what) + " timestamp " + std::to_string(t) + " us goes back " + std::to_string(behind) +
                 " us, beyond the reorder tolerance of " + std::to_string(config.reorder_tolerance_us) + " us");
  }
  ++counts.reordered;
  return latest;
}

void Pass::add_imu(const ImuSample& s, std::int64_t at) {
  if (!(std::isfinite(s.gx) && std::isfinite(s.gy) && std::isfinite(s.gz) && std::isfinite(s.ax) &&
        std::isfinite(s.ay) && std::isfinite(s.az)))
    fail(at, "IMU sample with a value that is not a finite number");
  if (const std::string why = implausible(s); !why.empty()) fail(at, "IMU sample: " + why);
  ImuSample kept = s;
  kept.t = ordered(s.t, latest_imu, at, "IMU sample");
  if (counts.imu_samples == 0) first_imu = kept.t;
  ++counts.imu_samples;
  if (imu_sink != nullptr) imu_sink->push_back(kept);
}

}  // namespace jaer

// ------------------------------------------------------------------------------------------

std::string_view to_string(JaerAedatVersion v) noexcept { return v == JaerAedatVersion::v2_0 ? "2.0" : "3.1"; }

std::optional<JaerAedatVersion> jaer_aedat_version(std::span<const std::uint8_t> first_bytes) noexcept {
  constexpr std::string_view prefix = "#!AER-DAT";
  if (first_bytes.size() < prefix.size() + 3) return std::nullopt;
  if (std::memcmp(first_bytes.data(), prefix.data(), prefix.size()) != 0) return std::nullopt;
  const std::string_view v(reinterpret_cast<const char*>(first_bytes.data()) + prefix.size(), 3);
  if (first_bytes.size() > prefix.size() + 3) {
    const std::uint8_t next = first_bytes[prefix.size() + 3];
    if (next != '\r' && next != '\n') return std::nullopt;
  }
  if (v == "2.0") return JaerAedatVersion::v2_0;
  if (v == "3.1") return JaerAedatVersion::v3_1;
  return std::nullopt;
}

bool is_jaer_aedat(std::span<const std::uint8_t> first_bytes) noexcept {
  return jaer_aedat_version(first_bytes).has_value();
}

struct JaerAedatReader::State {
  jaer::Pass pass;
  std::filesystem::path path;
};

JaerAedatReader::JaerAedatReader(const std::filesystem::path& path, Config config) : state_(std::make_unique<State>()) {
  state_->path = path;
  state_->pass.config = config;
  state_->pass.open(path);
}
JaerAedatReader::~JaerAedatReader() = default;
JaerAedatReader::JaerAedatReader(JaerAedatReader&&) noexcept = default;
JaerAedatReader& JaerAedatReader::operator=(JaerAedatReader&&) noexcept = default;

bool JaerAedatReader::read(EventBuffer& batch) {
  batch.clear();
  state_->pass.decode(batch);
  return !batch.empty();
}

JaerAedatVersion JaerAedatReader::version() const noexcept { return state_->pass.header.version; }
const std::string& JaerAedatReader::device() const noexcept { return state_->pass.device; }
cv::Size JaerAedatReader::resolution() const noexcept { return state_->pass.size; }
const JaerAedatCounts& JaerAedatReader::counts() const noexcept { return state_->pass.counts; }
const std::string& JaerAedatReader::salvage_summary() const noexcept { return state_->pass.salvaged; }

std::vector<ImuSample> JaerAedatReader::imu() const {
  jaer::Pass pass;
  pass.config = state_->pass.config;
  pass.open(state_->path);
  std::vector<ImuSample> out;
  pass.imu_sink = &out;
  EventBuffer scratch;
  scratch.reserve(pass.config.batch_size);
  do {
    scratch.clear();
    pass.decode(scratch);
  } while (!scratch.empty());
  return out;
}

JaerAedatInfo JaerAedatReader::describe(const std::filesystem::path& path, Config config) {
  jaer::Pass pass;
  pass.config = config;
  pass.open(path);
  EventBuffer batch;
  batch.reserve(pass.config.batch_size);
  do {
    batch.clear();
    pass.decode(batch);
  } while (!batch.empty());
  JaerAedatInfo info;
  info.version = pass.header.version;
  info.device = pass.device;
  info.resolution = pass.size;
  info.counts = pass.counts;
  if (pass.counts.events > 0) info.first_t = pass.first_event, info.last_t = pass.latest_event;
  if (pass.counts.imu_samples > 0) info.imu_first_t = pass.first_imu, info.imu_last_t = pass.latest_imu;
  info.salvaged = pass.salvaged;
  return info;
}

}  // namespace evalt
