#include "evalt/io/logs/ulog_writer.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <Eigen/Geometry>

#include "evalt/core/atomic_file.hpp"
#include "evalt/core/error.hpp"

namespace evalt {
namespace {

template <class T>
void put(std::string& out, T v) {
  char b[sizeof v];
  std::memcpy(b, &v, sizeof v);  // little-endian, as the format
  out.append(b, sizeof v);
}

void message(std::string& out, char type, std::string_view payload) {
  put(out, static_cast<std::uint16_t>(payload.size()));
  out += type;
  out.append(payload);
}

struct Topic {
  const char* format;  // "name:fields"
  std::uint16_t id;
};
constexpr Topic attitude{"vehicle_attitude:uint64_t timestamp;float[4] q;", 0};
constexpr Topic airspeed{"airspeed_validated:uint64_t timestamp;float true_airspeed_m_s;", 1};
constexpr Topic imu{"sensor_combined:uint64_t timestamp;float[3] gyro_rad;float[3] accelerometer_m_s2;", 2};
constexpr Topic gps{
    "vehicle_gps_position:uint64_t timestamp;uint64_t time_utc_usec;int32_t alt;uint8_t fix_type;uint8_t[3] "
    "_padding0;",
    3};
constexpr Topic home{"home_position:uint64_t timestamp;float alt;", 4};
constexpr Topic local{"vehicle_local_position:uint64_t timestamp;float vx;float vy;float vz;", 5};

}  // namespace

std::int64_t px4_clock(std::int64_t t, std::int64_t first_t, const Px4LogOptions& options) {
  const double elapsed = static_cast<double>(t - first_t);
  return options.boot_us + std::llround(elapsed * (1 + options.drift_ppm * 1e-6));
}

void write_px4_log(const std::filesystem::path& path, const FlightLogs& logs, const Px4LogOptions& options) {
  if (logs.telemetry.empty() || logs.imu.empty()) throw ConfigError("write_px4_log: no telemetry or IMU");
  if (options.gyro_period_us <= 0) throw ConfigError("write_px4_log: gyro_period_us must be > 0");
  const std::int64_t first = std::min(logs.telemetry.front().t, logs.imu.front().t);
  const auto clock = [&](std::int64_t t) { return static_cast<std::uint64_t>(px4_clock(t, first, options)); };
  // Data messages by autopilot time: the logger writes them as they come.
  std::vector<std::pair<std::uint64_t, std::string>> data;
  const auto add = [&](const Topic& topic, std::int64_t t, const std::string& body) {
    std::string p;
    put(p, topic.id);
    put(p, clock(t));
    p += body;
    data.emplace_back(clock(t), std::move(p));
  };
  for (const TelemetrySample& s : logs.telemetry) {
    const Eigen::Quaterniond q = Eigen::AngleAxisd(s.yaw.value_or(0), Eigen::Vector3d::UnitZ()) *
                                 Eigen::AngleAxisd(s.pitch, Eigen::Vector3d::UnitY()) *
                                 Eigen::AngleAxisd(s.roll, Eigen::Vector3d::UnitX());
    std::string b;
    for (const double c : {q.w(), q.x(), q.y(), q.z()}) put(b, static_cast<float>(c));
    add(attitude, s.t, b);
    b.clear();
    put(b, static_cast<float>(s.airspeed));
    add(airspeed, s.t, b);
    if (s.vn && s.ve && s.vd) {
      b.clear();
      for (const double v : {*s.vn, *s.ve, *s.vd}) put(b, static_cast<float>(v));
      add(local, s.t, b);
    } else if (s.groundspeed) {  // the speed without its direction: vz unknown
      b.clear();
      for (const double v : {*s.groundspeed, 0.0, std::nan("")}) put(b, static_cast<float>(v));
      add(local, s.t, b);
    }
  }
  // The autopilot's IMU samples on its own period (on the camera's clock here: the clock
  // mapping above moves them with the rest).
  std::size_t j = 0;
  for (std::int64_t t = logs.imu.front().t; t <= logs.imu.back().t; t += options.gyro_period_us) {
    while (j + 1 < logs.imu.size() && logs.imu[j + 1].t <= t) ++j;
    const ImuSample& a = logs.imu[j];
    const ImuSample& b2 = j + 1 < logs.imu.size() ? logs.imu[j + 1] : a;
    const double f = b2.t == a.t ? 0.0 : static_cast<double>(t - a.t) / static_cast<double>(b2.t - a.t);
    std::string b;
    for (const auto& [x, y] :
         {std::pair{a.gx, b2.gx}, {a.gy, b2.gy}, {a.gz, b2.gz}, {a.ax, b2.ax}, {a.ay, b2.ay}, {a.az, b2.az}}) {
      put(b, static_cast<float>(x + f * (y - x)));
    }
    add(imu, t, b);
  }
  for (const GroundTruthSample& g : logs.truth) {
    std::string b;
    put(b, static_cast<std::uint64_t>(g.t + options.gps_time_error_us));
    put(b, static_cast<std::int32_t>(std::lround((g.altitude + options.ground_alt_m) * 1e3)));
    put(b, static_cast<std::uint8_t>(6));  // RTK fixed
    add(gps, g.t, b);
  }
  std::string home_body;
  put(home_body, static_cast<float>(options.ground_alt_m));
  add(home, first, home_body);
  std::stable_sort(data.begin(), data.end(), [](const auto& a, const auto& b) { return a.first < b.first; });

  std::string out = "ULog";
  out += std::string("\x01\x12\x35\x01", 4);
  put(out, static_cast<std::uint64_t>(options.boot_us));
  message(out, 'B', std::string(40, '\0'));
  for (const Topic* t : {&attitude, &airspeed, &imu, &gps, &home, &local}) message(out, 'F', t->format);
  const std::string key = "char[3] sys_name";
  message(out, 'I', std::string(1, static_cast<char>(key.size())) + key + "PX4");
  for (const Topic* t : {&attitude, &airspeed, &imu, &gps, &home, &local}) {
    std::string p(1, '\0');  // multi-instance 0
    put(p, t->id);
    const std::string_view f(t->format);
    p.append(f.substr(0, f.find(':')));
    message(out, 'A', p);
  }
  for (const auto& [t, p] : data) message(out, 'D', p);
  AtomicOutputFile file(path);
  file.write(out);
  file.commit();
}

}  // namespace evalt
