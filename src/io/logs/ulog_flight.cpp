#include "evalt/io/logs/ulog_flight.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <map>
#include <unordered_map>
#include <unordered_set>
#include <utility>

#include <nlohmann/json.hpp>

#include "evalt/core/error.hpp"

namespace evalt {
namespace {

constexpr int downward_facing = 25;  // PX4's ROTATION_DOWNWARD_FACING

/// A (time, value) series, interpolated linearly inside its span.
struct Series {
  std::vector<std::pair<std::int64_t, double>> points;

  /// Linear between the samples around `t`, unless they are more than `max_gap_us` apart.
  std::optional<double> at(std::int64_t t, std::int64_t max_gap_us) const {
    if (points.empty() || t < points.front().first || t > points.back().first) return std::nullopt;
    const auto it =
        std::lower_bound(points.begin(), points.end(), t, [](const auto& p, std::int64_t v) { return p.first < v; });
    if (it->first == t || it == points.begin()) return it->second;
    const auto& a = *std::prev(it);
    if (it->first - a.first > max_gap_us) return std::nullopt;
    const double f = static_cast<double>(t - a.first) / static_cast<double>(it->first - a.first);
    return a.second + f * (it->second - a.second);
  }
};

struct Attitude {
  std::int64_t t;
  double roll, pitch, yaw;
};

/// Roll, pitch and yaw of a body-FRD-to-NED quaternion (w, x, y, z), the aerospace sequence.
Attitude euler(std::int64_t t, double w, double x, double y, double z) {
  const double n = std::sqrt(w * w + x * x + y * y + z * z);
  if (n > 0) {
    w /= n;
    x /= n;
    y /= n;
    z /= n;
  }
  return {t, std::atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y)),
          std::asin(std::clamp(2 * (w * y - z * x), -1.0, 1.0)),
          std::atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))};
}

/// The fields one role reads from its topic, looked up when the topic is subscribed.
struct Role {
  enum Kind { attitude, airspeed, groundspeed, imu, gps, home, lidar, gyro_bias } kind;
  std::vector<const UlogField*> fields;
  const UlogField* optional = nullptr;
  double altitude_to_m = 1e-3;     ///< gps: `alt` is in millimetres, `altitude_msl_m` in metres
  const UlogField* utc = nullptr;  ///< gps: `time_utc_usec`
};

/// UTC minus the log's clock from a GPS sample, when it carries GPS time.
std::optional<std::int64_t> utc_offset_of(const UlogMessage& m, const UlogField* utc) {
  if (utc == nullptr || utc->type != UlogType::uint64) return std::nullopt;
  std::uint64_t u = 0;
  std::memcpy(&u, m.payload.data() + utc->offset, sizeof u);
  if (u == 0 || u >= (std::uint64_t{1} << 62)) return std::nullopt;
  return static_cast<std::int64_t>(u) - m.timestamp_us;
}

/// An altitude above sea level that a GPS or a home position could give; else damage.
bool plausible_altitude(double m) {
  return std::isfinite(m) && m >= min_plausible_altitude_m && m <= max_plausible_altitude_m;
}

std::optional<std::int64_t> median(std::vector<std::int64_t> v) {
  if (v.empty()) return std::nullopt;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

const UlogField& need(const UlogSubscription& s, const std::string& field, const std::string& source) {
  const UlogField* f = s.format->find(field);
  if (f == nullptr) throw InputError(source, "topic '" + s.topic + "' has no field '" + field + "'");
  return *f;
}

/// Text as a terminal can show it: bytes outside printable ASCII as \xNN.
std::string escaped(std::string_view text) {
  std::string out;
  for (const char c : text) {
    if (c >= 0x20 && c < 0x7f) {
      out += c;
      continue;
    }
    char code[8];
    std::snprintf(code, sizeof code, "\\x%02x", static_cast<unsigned>(static_cast<unsigned char>(c)));
    out += code;
  }
  return out;
}

/// A mapping's topic: `name`, or `name:N` for multi-instance id N (a ULog topic name holds no
/// ':', its format message uses it as the separator).
struct TopicRef {
  std::string name;
  int instance = 0;
  bool matches(const UlogSubscription& s) const { return s.multi_id == instance && s.topic == name; }
  std::string text() const { return "'" + name + "' (instance " + std::to_string(instance) + ")"; }
};

TopicRef topic_ref(const std::string& spec, int instance) {
  const auto colon = spec.find(':');
  if (colon == std::string::npos) return {spec, instance};
  const std::string id = spec.substr(colon + 1);
  if (colon == 0 || id.empty() || id.size() > 3 || id.find_first_not_of("0123456789") != std::string::npos ||
      std::stoi(id) > 255) {
    throw ConfigError("ULog topic '" + spec + "': give a name, or name:N with the instance N in 0..255");
  }
  return {spec.substr(0, colon), std::stoi(id)};
}

}  // namespace

std::vector<std::string> ulog_warnings(const UlogFlight& flight) {
  std::vector<std::string> out;
  if (flight.out_of_order > 0) {
    out.push_back(std::to_string(flight.out_of_order) +
                  " data messages skipped: their time ran back within their topic");
  }
  if (flight.time_jumps > 0) {
    out.push_back(std::to_string(flight.time_jumps) +
                  " data messages skipped: their time jumped over a day beyond the log's (damaged timestamps)");
  }
  if (flight.bad_altitudes > 0) {
    out.push_back(std::to_string(flight.bad_altitudes) +
                  " GPS or home altitudes left out: not finite, or outside -1 km .. 100 km of sea level");
  }
  if (flight.unknown_messages > 0) {
    out.push_back(std::to_string(flight.unknown_messages) +
                  " messages of a type the ULog format does not define skipped (a newer logger, or damage)");
  }
  if (!flight.truncation.empty()) out.push_back("log cut off: read to its last whole message; " + flight.truncation);
  return out;
}

std::string_view to_string(UlogTruthSource s) noexcept {
  switch (s) {
    case UlogTruthSource::automatic:
      return "automatic";
    case UlogTruthSource::rtk:
      return "rtk";
    case UlogTruthSource::lidar:
      return "lidar";
    case UlogTruthSource::none:
      return "none";
  }
  return "none";
}

bool is_ulog_path(const std::filesystem::path& path) { return path.extension() == ".ulg"; }

/// The IMU's rates less the EKF's bias at their times (held outside the bias' span).
void subtract_gyro_bias(const std::array<Series, 3>& bias, UlogFlight& out) {
  const auto at = [](const Series& s, std::int64_t t) {
    if (t <= s.points.front().first) return s.points.front().second;
    if (t >= s.points.back().first) return s.points.back().second;
    return *s.at(t, std::numeric_limits<std::int64_t>::max());
  };
  for (ImuSample& m : out.logs.imu) {
    m.gx -= at(bias[0], m.t);
    m.gy -= at(bias[1], m.t);
    m.gz -= at(bias[2], m.t);
  }
  out.gyro_bias_samples = static_cast<std::int64_t>(bias[0].points.size());
  for (std::size_t k = 0; k < 3; ++k) {
    double sum = 0;
    for (const auto& [t, b] : bias[k].points) sum += b;
    out.mean_gyro_bias[k] = sum / static_cast<double>(bias[k].points.size());
  }
}

UlogFlight read_ulog_flight(const std::filesystem::path& path, const UlogMapping& mapping) {
  const std::string source = path.string();
  UlogReader reader(path);
  std::map<std::uint16_t, Role> roles;
  std::vector<Attitude> attitude;
  Series airspeed, groundspeed, home, vn, ve, vd;
  std::vector<std::pair<std::int64_t, double>> rtk_alt_m, lidar_m;
  std::vector<std::int64_t> utc_offsets;
  std::array<Series, 3> ekf_gyro_bias;
  UlogFlight out;
  bool imu_seen = false, airspeed_seen = false, imu_keeps_bias = false;

  // Truth topics are read only when that truth is wanted; in the automatic choice a topic
  // without the fields simply does not give truth.
  const bool want_rtk = mapping.truth == UlogTruthSource::rtk || mapping.truth == UlogTruthSource::automatic;
  const bool want_lidar = mapping.truth == UlogTruthSource::lidar || mapping.truth == UlogTruthSource::automatic;
  const auto optional_fields = [&](const UlogSubscription& s, std::initializer_list<const char*> names,
                                   bool required) -> std::optional<std::vector<const UlogField*>> {
    std::vector<const UlogField*> out;
    for (const char* n : names) {
      const UlogField* f = s.format->find(n);
      if (f == nullptr && required) need(s, n, source);
      if (f == nullptr) return std::nullopt;
      out.push_back(f);
    }
    return out;
  };
  const TopicRef attitude_topic = topic_ref(mapping.attitude_topic, mapping.instance),
                 airspeed_topic = topic_ref(mapping.airspeed_topic, mapping.instance),
                 groundspeed_topic = topic_ref(mapping.groundspeed_topic, mapping.instance),
                 imu_topic = topic_ref(mapping.imu_topic, mapping.instance),
                 gps_topic = topic_ref(mapping.gps_topic, mapping.instance),
                 home_topic = topic_ref(mapping.home_topic, mapping.instance),
                 lidar_topic = topic_ref(mapping.lidar_topic, mapping.instance);
  const std::optional<TopicRef> gyro_bias_topic =
      mapping.gyro_bias_topic.empty() ? std::nullopt
                                      : std::optional<TopicRef>(topic_ref(mapping.gyro_bias_topic, mapping.instance));
  const auto role_for = [&](const UlogSubscription& s) -> std::optional<Role> {
    if (attitude_topic.matches(s)) {
      return Role{
          Role::attitude,
          {&need(s, "q[0]", source), &need(s, "q[1]", source), &need(s, "q[2]", source), &need(s, "q[3]", source)}};
    }
    if (airspeed_topic.matches(s)) {
      airspeed_seen = true;
      return Role{Role::airspeed, {&need(s, mapping.airspeed_field, source)}};
    }
    if (groundspeed_topic.matches(s)) {
      if (auto f = optional_fields(s, {"vx", "vy"}, false)) return Role{Role::groundspeed, *f, s.format->find("vz")};
      return std::nullopt;
    }
    if (imu_topic.matches(s)) {
      imu_seen = true;
      if (s.format->find("gyro_rad[0]") != nullptr) {
        imu_keeps_bias = true;
        return Role{Role::imu,
                    {&need(s, "gyro_rad[0]", source), &need(s, "gyro_rad[1]", source), &need(s, "gyro_rad[2]", source),
                     &need(s, "accelerometer_m_s2[0]", source), &need(s, "accelerometer_m_s2[1]", source),
                     &need(s, "accelerometer_m_s2[2]", source)}};
      }
      return Role{Role::imu, {&need(s, "xyz[0]", source), &need(s, "xyz[1]", source), &need(s, "xyz[2]", source)}};
    }
    if (gyro_bias_topic && gyro_bias_topic->matches(s)) {
      if (auto f = optional_fields(s, {"gyro_bias[0]", "gyro_bias[1]", "gyro_bias[2]"}, false)) {
        return Role{Role::gyro_bias, *f};
      }
      return std::nullopt;
    }
    const bool explicit_truth = mapping.truth != UlogTruthSource::automatic;
    if (gps_topic.matches(s)) {
      // PX4 before v1.15 logs `alt` (int32, mm), later `altitude_msl_m` (float64, m). GPS time
      // is read whatever the truth.
      Role gps{Role::gps, {}, nullptr, 1e-3, s.format->find("time_utc_usec")};
      if (!want_rtk) return gps;
      if (auto f = optional_fields(s, {"alt", "fix_type"}, false)) {
        gps.fields = *f;
      } else if (auto g = optional_fields(s, {"altitude_msl_m", "fix_type"}, explicit_truth)) {
        gps.fields = *g;
        gps.altitude_to_m = 1.0;
      }
      return gps;
    }
    if (want_rtk && home_topic.matches(s)) {
      if (auto f = optional_fields(s, {"alt"}, false)) return Role{Role::home, *f};
      return std::nullopt;
    }
    if (want_lidar && lidar_topic.matches(s)) {
      if (auto f = optional_fields(s, {"current_distance"}, explicit_truth)) {
        return Role{Role::lidar, *f, s.format->find("orientation")};
      }
    }
    return std::nullopt;
  };

  UlogMessage m;
  while (reader.next(m)) {
    if (m.kind == UlogMessage::Kind::subscription) {
      if (auto r = role_for(*m.subscription)) roles.emplace(m.subscription->msg_id, std::move(*r));
      continue;
    }
    if (m.kind != UlogMessage::Kind::data) continue;
    const auto it = roles.find(m.subscription->msg_id);
    if (it == roles.end()) continue;
    const Role& r = it->second;
    const auto value = [&](std::size_t i) { return ulog_number(m.payload, *r.fields[i]); };
    const std::int64_t t = m.timestamp_us;
    switch (r.kind) {
      case Role::attitude: {
        const double w = value(0), x = value(1), y = value(2), z = value(3);
        const double n = w * w + x * x + y * y + z * z;
        if (std::isfinite(n) && n > 0.25 && n < 4) attitude.push_back(euler(t, w, x, y, z));  // else not a rotation
        break;
      }
      case Role::airspeed:
        if (std::isfinite(value(0))) airspeed.points.emplace_back(t, value(0));
        break;
      case Role::groundspeed:
        if (std::isfinite(value(0)) && std::isfinite(value(1))) {
          groundspeed.points.emplace_back(t, std::hypot(value(0), value(1)));
          const double down = r.optional != nullptr ? ulog_number(m.payload, *r.optional) : std::nan("");
          if (std::isfinite(down)) {
            vn.points.emplace_back(t, value(0));
            ve.points.emplace_back(t, value(1));
            vd.points.emplace_back(t, down);
          }
        }
        break;
      case Role::imu:
        if (!std::isfinite(value(0)) || !std::isfinite(value(1)) || !std::isfinite(value(2))) break;
        if (r.fields.size() == 6) {
          if (!std::isfinite(value(3)) || !std::isfinite(value(4)) || !std::isfinite(value(5))) break;
          out.logs.imu.push_back({t, value(0), value(1), value(2), value(3), value(4), value(5)});
        } else {
          out.logs.imu.push_back({t, value(0), value(1), value(2), 0, 0, 0});
        }
        break;
      case Role::gps:
        ++out.gps_samples;
        if (const auto u = utc_offset_of(m, r.utc)) utc_offsets.push_back(*u);
        if (r.fields.size() == 2 && value(1) >= mapping.min_rtk_fix) {
          const double alt_m = value(0) * r.altitude_to_m;
          ++out.rtk_samples;
          if (plausible_altitude(alt_m)) {
            rtk_alt_m.emplace_back(t, alt_m);
          } else {
            ++out.bad_altitudes;
          }
        }
        break;
      case Role::home:
        if (plausible_altitude(value(0))) {
          home.points.emplace_back(t, value(0));
        } else {
          ++out.bad_altitudes;
        }
        break;
      case Role::lidar:
        if (r.optional != nullptr && ulog_number(m.payload, *r.optional) != downward_facing) break;
        if (std::isfinite(value(0)) && value(0) > 0) lidar_m.emplace_back(t, value(0));
        break;
      case Role::gyro_bias: {
        // A rate beyond 1 rad/s is no bias an EKF keeps: damage, left out.
        const auto plausible = [](double b) { return std::isfinite(b) && std::abs(b) <= 1.0; };
        if (!plausible(value(0)) || !plausible(value(1)) || !plausible(value(2))) break;
        for (std::size_t k = 0; k < 3; ++k) ekf_gyro_bias[k].points.emplace_back(t, value(k));
        break;
      }
    }
  }
  if (imu_keeps_bias && !ekf_gyro_bias[0].points.empty()) subtract_gyro_bias(ekf_gyro_bias, out);
  out.truncation = reader.truncation();
  out.out_of_order = reader.out_of_order_messages();
  out.time_jumps = reader.time_jump_messages();
  out.unknown_messages = reader.unknown_messages();
  out.utc_offset_us = median(std::move(utc_offsets));
  if (!imu_seen) throw InputError(source, "no topic " + imu_topic.text() + " for the IMU");
  if (!airspeed_seen) {
    throw InputError(source, "no topic " + airspeed_topic.text() + " for the airspeed");
  }
  if (attitude.empty()) throw InputError(source, "no " + attitude_topic.text() + " samples for the attitude");

  for (const Attitude& a : attitude) {
    const auto v = airspeed.at(a.t, mapping.max_gap_us);
    if (!v) continue;
    out.logs.telemetry.push_back({a.t, *v, a.roll, a.pitch, a.yaw, groundspeed.at(a.t, mapping.max_gap_us),
                                  vn.at(a.t, mapping.max_gap_us), ve.at(a.t, mapping.max_gap_us),
                                  vd.at(a.t, mapping.max_gap_us)});
  }

  UlogTruthSource truth = mapping.truth;
  if (truth == UlogTruthSource::rtk && rtk_alt_m.empty() && out.rtk_samples > 0) {
    throw InputError(source, "RTK truth asked for, but none of the " + std::to_string(out.rtk_samples) + " '" +
                                 gps_topic.name + "' samples with an RTK fix has a plausible altitude");
  }
  if (truth == UlogTruthSource::rtk && rtk_alt_m.empty()) {
    throw InputError(source, "RTK truth asked for, but none of the " + std::to_string(out.gps_samples) + " '" +
                                 gps_topic.name +
                                 "' samples has an RTK fix (fix type >= " + std::to_string(mapping.min_rtk_fix) + ")");
  }
  if (truth == UlogTruthSource::lidar && lidar_m.empty()) {
    throw InputError(source, "lidar truth asked for, but the log has no downward '" + lidar_topic.name + "' range");
  }
  if (truth == UlogTruthSource::automatic) {
    truth = !rtk_alt_m.empty() ? UlogTruthSource::rtk
            : !lidar_m.empty() ? UlogTruthSource::lidar
                               : UlogTruthSource::none;
  }
  out.truth_source = truth;
  if (truth == UlogTruthSource::rtk) {
    out.ground_alt_m = mapping.ground_alt_m;
    if (!out.ground_alt_m && !home.points.empty()) out.ground_alt_m = home.points.front().second;
    if (!out.ground_alt_m) {
      throw ConfigError(source + ": RTK ground truth needs the ground's altitude: the log has no '" + home_topic.name +
                        "'" + (out.bad_altitudes > 0 ? " with a plausible altitude" : "") +
                        "; give it (--ground-alt-m)");
    }
    for (const auto& [t, alt] : rtk_alt_m) out.logs.truth.push_back({t, alt - *out.ground_alt_m, {}});
  } else if (truth == UlogTruthSource::lidar) {
    for (const auto& [t, d] : lidar_m) {
      // The range along the body's down axis, tilted by the attitude nearest in time.
      const auto a = std::lower_bound(attitude.begin(), attitude.end(), t,
                                      [](const Attitude& x, std::int64_t v) { return x.t < v; });
      const Attitude& near = a == attitude.end()                                        ? attitude.back()
                             : a == attitude.begin() || a->t - t <= t - std::prev(a)->t ? *a
                                                                                        : *std::prev(a);
      out.logs.truth.push_back({t, d * std::cos(near.roll) * std::cos(near.pitch), {}});
    }
  }
  return out;
}

UlogInfo describe_ulog(const std::filesystem::path& path) {
  UlogReader reader(path);
  UlogInfo info;
  info.version = reader.version();
  info.start_us = reader.start_time_us();
  info.file_bytes = reader.file_size();
  info.appended_data = reader.has_appended_data();
  std::map<std::pair<std::string, int>, UlogTopicInfo> topics;
  std::map<std::uint16_t, std::array<const UlogField*, 3>> gps;  // fix_type, time_utc_usec, alt
  std::vector<std::int64_t> utc_offsets;
  std::size_t logged_bytes = 0;
  bool any = false;
  UlogMessage m;
  while (reader.next(m)) {
    switch (m.kind) {
      case UlogMessage::Kind::subscription: {
        const UlogSubscription& s = *m.subscription;
        auto& t = topics[{s.topic, s.multi_id}];
        t.topic = s.topic;
        t.instance = s.multi_id;
        if (s.topic == "vehicle_gps_position" && s.multi_id == 0) {
          gps[s.msg_id] = {s.format->find("fix_type"), s.format->find("time_utc_usec"), s.format->find("alt")};
        }
        break;
      }
      case UlogMessage::Kind::data: {
        const UlogSubscription& s = *m.subscription;
        auto& t = topics[{s.topic, s.multi_id}];
        if (t.samples++ == 0) t.first_us = m.timestamp_us;
        t.last_us = m.timestamp_us;
        if (!any || m.timestamp_us < info.first_us) info.first_us = m.timestamp_us;
        if (!any || m.timestamp_us > info.last_us) info.last_us = m.timestamp_us;
        any = true;
        if (s.topic == "airspeed_validated" && s.multi_id == 0) ++info.airspeed_samples;
        if (const auto g = gps.find(s.msg_id); g != gps.end()) {
          ++info.gps_samples;
          if (const UlogField* fix = g->second[0]) {
            const int f = static_cast<int>(ulog_number(m.payload, *fix));
            info.min_fix = info.min_fix < 0 ? f : std::min(info.min_fix, f);
            info.max_fix = std::max(info.max_fix, f);
            if (f >= 5) ++info.rtk_samples;
          }
          if (const auto u = utc_offset_of(m, g->second[1])) utc_offsets.push_back(*u);
        }
        break;
      }
      case UlogMessage::Kind::logged_string: {
        // The first ones, within bounds; after the first left out, the rest are too.
        std::string l = "[";
        l.append(std::to_string(m.timestamp_us)).append(" us] ");
        if (info.logged_strings_left_out > 0 || info.logged_strings.size() >= max_logged_strings ||
            logged_bytes + l.size() + m.text.size() > max_logged_string_bytes) {
          ++info.logged_strings_left_out;
          break;
        }
        l.append(m.text);
        logged_bytes += l.size();
        info.logged_strings.push_back(std::move(l));
      } break;
      case UlogMessage::Kind::parameter:
        ++info.parameter_changes;
        break;
      case UlogMessage::Kind::dropout:
        ++info.dropouts;
        info.dropout_ms += m.dropout_ms;
        break;
      default:
        break;
    }
  }
  for (auto& [key, t] : topics) info.topics.push_back(std::move(t));
  info.info = reader.info();
  for (const UlogValue& v : reader.multi_info()) info.multi_info_keys.push_back(v.name);
  info.parameters = reader.parameters();
  info.parameters_left_out = reader.parameters_left_out();
  info.unknown_messages = reader.unknown_messages();
  info.out_of_order = reader.out_of_order_messages();
  info.time_jumps = reader.time_jump_messages();
  info.truncation = reader.truncation();
  info.utc_offset_us = median(std::move(utc_offsets));
  return info;
}

namespace {

const UlogValue* find(const std::vector<UlogValue>& values, std::string_view name) {
  for (const UlogValue& v : values) {
    if (v.name == name) return &v;
  }
  return nullptr;
}

constexpr const char* key_parameters[] = {"FW_AIRSPD_TRIM", "FW_AIRSPD_MIN", "FW_AIRSPD_MAX", "SYS_AUTOSTART",
                                          "MAV_TYPE"};

/// A value as JSON: integer types as integers, floats as numbers, text as strings.
nlohmann::ordered_json json_value(const UlogValue& v) {
  if (!v.number) return v.text;
  if (v.type == "float" || v.type == "double") return *v.number;
  const auto j = nlohmann::ordered_json::parse(v.text, nullptr, false);  // the integer's exact text
  return j.is_number() ? j : nlohmann::ordered_json(*v.number);
}

/// `values` as a JSON object by name, in their order, built in linear time: ordered_json's
/// `operator[]` searches the keys so far (180,000 parameters took 31 s). A name given twice
/// keeps its first value, as the text's lookup does (the reader gives each name once).
nlohmann::ordered_json json_object(const std::vector<UlogValue>& values) {
  nlohmann::ordered_json out = nlohmann::ordered_json::object();
  auto& members = out.get_ref<nlohmann::ordered_json::object_t&>();
  members.reserve(values.size());
  std::unordered_set<std::string_view> seen(values.size());
  for (const UlogValue& v : values) {
    if (seen.insert(v.name).second) members.emplace_back(v.name, json_value(v));
  }
  return out;
}

/// How many times each name comes, in the order of their first coming (linear, as above).
nlohmann::ordered_json json_counts(const std::vector<std::string>& names) {
  nlohmann::ordered_json out = nlohmann::ordered_json::object();
  auto& members = out.get_ref<nlohmann::ordered_json::object_t&>();
  std::unordered_map<std::string_view, std::size_t> place;
  for (const std::string& n : names) {
    const auto [it, first] = place.try_emplace(n, members.size());
    if (first) {
      members.emplace_back(n, 1);
    } else {
      auto& count = (members.begin() + static_cast<std::ptrdiff_t>(it->second))->second;
      count = count.get<std::int64_t>() + 1;
    }
  }
  return out;
}

}  // namespace

std::string ulog_info_text(const std::string& file, const UlogInfo& info) {
  std::string s =
      file + ": PX4 ULog version " + std::to_string(info.version) + ", " + std::to_string(info.file_bytes) + " bytes\n";
  const auto line = [&](const std::string& k, const std::string& v) { s += "  " + k + ": " + v + "\n"; };
  for (const char* k : {"sys_name", "ver_hw", "ver_sw", "sys_os_name"}) {
    if (const UlogValue* v = find(info.info, k)) line(k, escaped(v->text));
  }
  char buf[96];
  std::snprintf(buf, sizeof buf, "%lld .. %lld us since boot (%.1f s)", static_cast<long long>(info.first_us),
                static_cast<long long>(info.last_us), static_cast<double>(info.last_us - info.first_us) * 1e-6);
  line("data", buf);
  for (const char* k : key_parameters) {
    if (const UlogValue* v = find(info.parameters, k)) line(k, v->text);
  }
  std::string parameters = std::to_string(info.parameters.size());
  if (info.parameters_left_out > 0) {
    parameters += " (" + std::to_string(info.parameters_left_out) + " more left out: only the first " +
                  std::to_string(info.parameters.size()) + " keys are kept)";
  }
  line("parameters", parameters);
  line("airspeed", info.airspeed_samples > 0 ? std::to_string(info.airspeed_samples) + " airspeed_validated samples"
                                             : "none (no airspeed_validated)");
  std::string gps = std::to_string(info.gps_samples) + " samples";
  if (info.gps_samples > 0) {
    gps += ", fix type " + std::to_string(info.min_fix) + ".." + std::to_string(info.max_fix) + ", " +
           std::to_string(info.rtk_samples) + " with an RTK fix";
  }
  line("gps", gps);
  if (info.utc_offset_us) line("utc offset", std::to_string(*info.utc_offset_us) + " us (UTC minus the log's clock)");
  std::string strings = std::to_string(info.logged_strings.size());
  if (info.logged_strings_left_out > 0) {
    strings += " (" + std::to_string(info.logged_strings_left_out) + " more left out: only the first " +
               std::to_string(max_logged_strings) + ", or 1 MiB of them, are kept)";
  }
  line("logged strings", strings);
  if (info.dropouts > 0)
    line("dropouts", std::to_string(info.dropouts) + " (" + std::to_string(info.dropout_ms) + " ms)");
  if (info.unknown_messages > 0) line("unknown messages skipped", std::to_string(info.unknown_messages));
  if (info.out_of_order > 0) line("data skipped, time ran back", std::to_string(info.out_of_order));
  if (info.time_jumps > 0) line("data skipped, time jumped a day ahead", std::to_string(info.time_jumps));
  if (!info.truncation.empty()) line("cut off", info.truncation);
  for (const std::string& l : info.logged_strings) line("logged", escaped(l));
  s += "  topics:\n";
  for (const UlogTopicInfo& t : info.topics) {
    std::snprintf(buf, sizeof buf, "    %-40s %3d %8lld\n", escaped(t.topic).c_str(), t.instance,
                  static_cast<long long>(t.samples));
    s += buf;
  }
  return s;
}

std::string ulog_info_json(const std::string& file, const UlogInfo& info) {
  using json = nlohmann::ordered_json;
  json j;
  j["file"] = file;
  j["format"] = "ulog";
  j["version"] = info.version;
  j["bytes"] = info.file_bytes;
  j["start_us"] = info.start_us;
  j["first_us"] = info.first_us;
  j["last_us"] = info.last_us;
  j["duration_s"] = static_cast<double>(info.last_us - info.first_us) * 1e-6;
  j["info"] = json_object(info.info);
  j["multi_info"] = json_counts(info.multi_info_keys);
  j["parameters"] = json_object(info.parameters);
  j["parameters_left_out"] = info.parameters_left_out;
  j["parameter_changes"] = info.parameter_changes;
  j["airspeed"] = info.airspeed_samples > 0;
  j["airspeed_samples"] = info.airspeed_samples;
  j["gps_samples"] = info.gps_samples;
  j["rtk_samples"] = info.rtk_samples;
  j["rtk"] = info.rtk_samples > 0;
  j["utc_offset_us"] = info.utc_offset_us ? json(*info.utc_offset_us) : json();
  j["logged_strings"] = info.logged_strings;
  j["logged_strings_left_out"] = info.logged_strings_left_out;
  j["dropouts"] = info.dropouts;
  j["dropout_ms"] = info.dropout_ms;
  j["unknown_messages"] = info.unknown_messages;
  j["out_of_order"] = info.out_of_order;
  j["time_jumps"] = info.time_jumps;
  j["appended_data"] = info.appended_data;
  j["truncated"] = info.truncation.empty() ? json() : json(info.truncation);
  json topics = json::array();
  for (const UlogTopicInfo& t : info.topics) {
    topics.push_back({{"topic", t.topic},
                      {"instance", t.instance},
                      {"samples", t.samples},
                      {"first_us", t.first_us},
                      {"last_us", t.last_us}});
  }
  j["topics"] = topics;
  return j.dump(2, ' ', false, json::error_handler_t::replace) + "\n";  // log text need not be UTF-8
}

}  // namespace evalt
