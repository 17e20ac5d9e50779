// The C++ side of the interop tests with node-mavlink, an independent MAVLink implementation:
//   interop_check frames OUT.bin OUT.json
//     frames node-mavlink encoded must decode here to the fields it lists;
//   interop_check write-all OUT.tlog; interop_check all OUT.tlog DECODED.jsonl
//     every message with every field set, encoded here, must decode there to the same;
//   interop_check live LIVE.csv OFFLINE.csv RECEIVED.jsonl
//     `evalt live` against a node-mavlink autopilot: estimates received, and as offline;
//   interop_check tlog RUN.tlog DECODED.jsonl TRACE.csv TELEMETRY.csv
//     every frame of an `evalt run --tlog` must decode there (node-mavlink's lines) to the
//     fields it has here, and carry the trace's fresh altitudes.
// Exit 0 when everything agrees; 1 with the differences on stderr.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "evalt/core/error.hpp"
#include "evalt/evaluation/trace.hpp"
#include "evalt/io/flights/sample_csv.hpp"
#include "evalt/mavlink/messages.hpp"
#include "evalt/mavlink/tlog.hpp"

namespace evalt::mavlink {
namespace {

using Json = nlohmann::json;

// The conventions of the node scripts: 64-bit integers and non-finite floats as strings.
Json value(float f) {
  if (std::isnan(f)) return "NaN";
  if (std::isinf(f)) return f > 0 ? "Infinity" : "-Infinity";
  return static_cast<double>(f);
}
Json value(std::uint64_t v) { return std::to_string(v); }
Json value(std::int64_t v) { return std::to_string(v); }
template <class T>
Json value(T v) {
  return v;
}
template <class T, std::size_t N>
Json value(const std::array<T, N>& a) {
  Json j = Json::array();
  for (const T& v : a) j.push_back(value(v));
  return j;
}

#define EVALT_FIELD(j, m, name) j[#name] = value(m.name)

Json fields_of(const Frame& f) {
  Json j = Json::object();
  if (const auto m = decode<Heartbeat>(f)) {
    EVALT_FIELD(j, (*m), type);
    EVALT_FIELD(j, (*m), autopilot);
    EVALT_FIELD(j, (*m), base_mode);
    EVALT_FIELD(j, (*m), custom_mode);
    EVALT_FIELD(j, (*m), system_status);
    EVALT_FIELD(j, (*m), mavlink_version);
  } else if (const auto m = decode<SystemTime>(f)) {
    EVALT_FIELD(j, (*m), time_unix_usec);
    EVALT_FIELD(j, (*m), time_boot_ms);
  } else if (const auto m = decode<Attitude>(f)) {
    EVALT_FIELD(j, (*m), time_boot_ms);
    EVALT_FIELD(j, (*m), roll);
    EVALT_FIELD(j, (*m), pitch);
    EVALT_FIELD(j, (*m), yaw);
    EVALT_FIELD(j, (*m), rollspeed);
    EVALT_FIELD(j, (*m), pitchspeed);
    EVALT_FIELD(j, (*m), yawspeed);
  } else if (const auto m = decode<LocalPositionNed>(f)) {
    EVALT_FIELD(j, (*m), time_boot_ms);
    EVALT_FIELD(j, (*m), x);
    EVALT_FIELD(j, (*m), y);
    EVALT_FIELD(j, (*m), z);
    EVALT_FIELD(j, (*m), vx);
    EVALT_FIELD(j, (*m), vy);
    EVALT_FIELD(j, (*m), vz);
  } else if (const auto m = decode<AttitudeQuaternion>(f)) {
    EVALT_FIELD(j, (*m), time_boot_ms);
    EVALT_FIELD(j, (*m), q1);
    EVALT_FIELD(j, (*m), q2);
    EVALT_FIELD(j, (*m), q3);
    EVALT_FIELD(j, (*m), q4);
    EVALT_FIELD(j, (*m), rollspeed);
    EVALT_FIELD(j, (*m), pitchspeed);
    EVALT_FIELD(j, (*m), yawspeed);
    EVALT_FIELD(j, (*m), repr_offset_q);
  } else if (const auto m = decode<VfrHud>(f)) {
    EVALT_FIELD(j, (*m), airspeed);
    EVALT_FIELD(j, (*m), groundspeed);
    EVALT_FIELD(j, (*m), heading);
    EVALT_FIELD(j, (*m), throttle);
    EVALT_FIELD(j, (*m), alt);
    EVALT_FIELD(j, (*m), climb);
  } else if (const auto m = decode<VisionPositionEstimate>(f)) {
    EVALT_FIELD(j, (*m), usec);
    EVALT_FIELD(j, (*m), x);
    EVALT_FIELD(j, (*m), y);
    EVALT_FIELD(j, (*m), z);
    EVALT_FIELD(j, (*m), roll);
    EVALT_FIELD(j, (*m), pitch);
    EVALT_FIELD(j, (*m), yaw);
    EVALT_FIELD(j, (*m), covariance);
    EVALT_FIELD(j, (*m), reset_counter);
  } else if (const auto m = decode<HighresImu>(f)) {
    EVALT_FIELD(j, (*m), time_usec);
    for (const auto& [name, v] : {std::pair{"xacc", m->xacc},
                                  {"yacc", m->yacc},
                                  {"zacc", m->zacc},
                                  {"xgyro", m->xgyro},
                                  {"ygyro", m->ygyro},
                                  {"zgyro", m->zgyro},
                                  {"xmag", m->xmag},
                                  {"ymag", m->ymag},
                                  {"zmag", m->zmag},
                                  {"abs_pressure", m->abs_pressure},
                                  {"diff_pressure", m->diff_pressure},
                                  {"pressure_alt", m->pressure_alt},
                                  {"temperature", m->temperature}}) {
      j[name] = value(v);
    }
    EVALT_FIELD(j, (*m), fields_updated);
    j["id"] = m->id_;
  } else if (const auto m = decode<Timesync>(f)) {
    EVALT_FIELD(j, (*m), tc1);
    EVALT_FIELD(j, (*m), ts1);
    EVALT_FIELD(j, (*m), target_system);
    EVALT_FIELD(j, (*m), target_component);
  } else if (const auto m = decode<DistanceSensor>(f)) {
    EVALT_FIELD(j, (*m), time_boot_ms);
    EVALT_FIELD(j, (*m), min_distance);
    EVALT_FIELD(j, (*m), max_distance);
    EVALT_FIELD(j, (*m), current_distance);
    EVALT_FIELD(j, (*m), type);
    j["id"] = m->id_;
    EVALT_FIELD(j, (*m), orientation);
    EVALT_FIELD(j, (*m), covariance);
    EVALT_FIELD(j, (*m), horizontal_fov);
    EVALT_FIELD(j, (*m), vertical_fov);
    EVALT_FIELD(j, (*m), quaternion);
    EVALT_FIELD(j, (*m), signal_quality);
  } else if (const auto m = decode<Odometry>(f)) {
    EVALT_FIELD(j, (*m), time_usec);
    EVALT_FIELD(j, (*m), frame_id);
    EVALT_FIELD(j, (*m), child_frame_id);
    EVALT_FIELD(j, (*m), x);
    EVALT_FIELD(j, (*m), y);
    EVALT_FIELD(j, (*m), z);
    EVALT_FIELD(j, (*m), q);
    EVALT_FIELD(j, (*m), vx);
    EVALT_FIELD(j, (*m), vy);
    EVALT_FIELD(j, (*m), vz);
    EVALT_FIELD(j, (*m), rollspeed);
    EVALT_FIELD(j, (*m), pitchspeed);
    EVALT_FIELD(j, (*m), yawspeed);
    EVALT_FIELD(j, (*m), pose_covariance);
    EVALT_FIELD(j, (*m), velocity_covariance);
    EVALT_FIELD(j, (*m), reset_counter);
    EVALT_FIELD(j, (*m), estimator_type);
    EVALT_FIELD(j, (*m), quality);
  }
  return j;
}

int failures = 0;
void fail(const std::string& what) {
  if (++failures <= 20) std::cerr << what << '\n';
}

/// Compares the fields node-mavlink gave with ours, one by one.
void compare(const std::string& where, const Json& theirs, const Json& ours) {
  for (auto it = theirs.begin(); it != theirs.end(); ++it) {
    if (!ours.contains(it.key())) {
      fail(where + ": field '" + it.key() + "' is not decoded here");
    } else if (ours[it.key()] != it.value()) {
      fail(where + ": " + it.key() + " is " + ours[it.key()].dump() + " here, " + it.value().dump() + " there");
    }
  }
  if (ours.size() != theirs.size())
    fail(where + ": " + std::to_string(ours.size()) + " fields here, " + std::to_string(theirs.size()) + " there");
}

int check_frames(const char* bin_path, const char* json_path) {
  std::ifstream bin(bin_path, std::ios::binary);
  const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(bin)), std::istreambuf_iterator<char>());
  const Json spec = Json::parse(std::ifstream(json_path));
  std::vector<Frame> frames;
  FrameParser parser(crc_extra_of);
  parser.push(bytes, [&](const Frame& f) { frames.push_back(f); });
  const Json& expected = spec.at("frames");
  if (frames.size() != expected.size()) {
    fail(std::to_string(frames.size()) + " frames decoded, " + std::to_string(expected.size()) + " encoded (" +
         std::to_string(parser.stats().bad_checksums) + " bad checksums)");
  }
  for (std::size_t i = 0; i < std::min(frames.size(), expected.size()); ++i) {
    const Json& e = expected[i];
    const Frame& f = frames[i];
    const std::string where = "frame " + std::to_string(i) + " (" + e.at("name").get<std::string>() + ", " +
                              e.at("case").get<std::string>() + ")";
    if (f.header.version != e.at("version") || f.header.sequence != e.at("seq") ||
        f.header.system_id != e.at("sysid") || f.header.component_id != e.at("compid") ||
        f.header.message_id != e.at("msgid")) {
      fail(where + ": header differs");
    }
    if (crc_extra_of(f.header.message_id) != e.at("crc_extra").get<int>()) fail(where + ": CRC_EXTRA differs");
    compare(where, e.at("fields"), fields_of(f));
  }
  std::printf("%zu frames from node-mavlink decoded, %d differences\n", frames.size(), failures);
  return failures == 0 ? 0 : 1;
}

/// Every record of the .tlog against node-mavlink's decoding of it: time, header, a good
/// checksum there, and every field.
std::vector<TlogRecord> compare_records(const char* tlog_path, const char* decoded_path) {
  std::vector<TlogRecord> records;
  TlogReader reader(tlog_path, crc_extra_of);
  for (TlogRecord r; reader.next(r);) records.push_back(r);
  std::vector<Json> theirs;
  Json summary;
  std::ifstream decoded(decoded_path);
  for (std::string line; std::getline(decoded, line);) {
    Json j = Json::parse(line);
    if (j.contains("summary"))
      summary = j["summary"];
    else
      theirs.push_back(std::move(j));
  }
  if (theirs.size() != records.size())
    fail(std::to_string(records.size()) + " records here, " + std::to_string(theirs.size()) + " decoded there");
  if (summary.value("bad_crc", -1) != 0 || summary.value("unknown", -1) != 0) fail("node-mavlink: " + summary.dump());
  for (std::size_t i = 0; i < std::min(records.size(), theirs.size()); ++i) {
    const TlogRecord& r = records[i];
    const Json& t = theirs[i];
    const std::string where = "record " + std::to_string(i);
    if (t.at("t_us") != std::to_string(r.t_us) || t.at("seq") != r.frame.header.sequence ||
        t.at("sysid") != r.frame.header.system_id || t.at("compid") != r.frame.header.component_id ||
        t.at("msgid") != r.frame.header.message_id || t.at("crc_ok") != true ||
        t.at("version") != r.frame.header.version) {
      fail(where + ": header, time or checksum differs: " + t.dump().substr(0, 200));
    }
    compare(where, t.at("fields"), fields_of(r.frame));
  }
  return records;
}

/// Every message evalt has, every field non-zero (extensions too), in MAVLink 2 and, for ids
/// below 256, 1: for node-mavlink to decode.
int write_all(const char* tlog_path) {
  TlogWriter tlog(tlog_path);
  for (const int version : {2, 1}) {
    FrameWriter w(42, 197, version);
    std::int64_t t = 1'000'000;
    const auto put = [&](std::span<const std::uint8_t> frame) { tlog.write(t += 1000, frame); };
    put(w.encode(
        Heartbeat{.custom_mode = 0xA1B2C3D4, .type = 18, .autopilot = 8, .base_mode = 0x81, .system_status = 4}));
    put(w.encode(SystemTime{.time_unix_usec = 18446744073709551000ULL, .time_boot_ms = 4000000001u}));
    put(w.encode(Attitude{.time_boot_ms = 77,
                          .roll = -0.75f,
                          .pitch = 0.1f,
                          .yaw = 3.125f,
                          .rollspeed = -1e-3f,
                          .pitchspeed = 2.5e-5f,
                          .yawspeed = -12.5f}));
    put(w.encode(LocalPositionNed{
        .time_boot_ms = 99, .x = 1.5f, .y = -2.25f, .z = -20.0f, .vx = 14.5f, .vy = -3.75f, .vz = 0.625f}));
    put(w.encode(AttitudeQuaternion{.time_boot_ms = 5,
                                    .q1 = 0.5f,
                                    .q2 = -0.5f,
                                    .q3 = 0.5f,
                                    .q4 = -0.5f,
                                    .rollspeed = 0.125f,
                                    .pitchspeed = -0.25f,
                                    .yawspeed = 1.5f,
                                    .repr_offset_q = {1, -2, 3, -4}}));
    put(w.encode(VfrHud{
        .airspeed = 15.25f, .groundspeed = 17.5f, .alt = 123.5f, .climb = -1.75f, .heading = 359, .throttle = 55}));
    VisionPositionEstimate v{
        .usec = (1ULL << 62) + 3, .x = 1, .y = -2, .z = -3, .roll = 0.25f, .pitch = -0.5f, .yaw = 2.5f};
    for (std::size_t i = 0; i < 21; ++i) v.covariance[i] = 0.5f + static_cast<float>(i);
    v.reset_counter = 9;
    put(w.encode(v));
    put(w.encode(HighresImu{.time_usec = 123456789012345ULL,
                            .xacc = 0.5f,
                            .yacc = -0.25f,
                            .zacc = -9.75f,
                            .xgyro = 0.01f,
                            .ygyro = -0.02f,
                            .zgyro = 0.03f,
                            .xmag = 0.2f,
                            .ymag = -0.1f,
                            .zmag = 0.4f,
                            .abs_pressure = 1013.25f,
                            .diff_pressure = 1.5f,
                            .pressure_alt = 120.5f,
                            .temperature = 21.5f,
                            .fields_updated = 0x1FFF,
                            .id_ = 2}));
    put(w.encode(Timesync{
        .tc1 = -9007199254740995LL, .ts1 = 8070450532247928833LL, .target_system = 7, .target_component = 201}));
    put(w.encode(DistanceSensor{.time_boot_ms = 1234,
                                .min_distance = 30,
                                .max_distance = 30000,
                                .current_distance = 2017,
                                .type = 4,
                                .id_ = 3,
                                .orientation = 25,
                                .covariance = 200,
                                .horizontal_fov = 0.5f,
                                .vertical_fov = 0.25f,
                                .quaternion = {1, 0.5f, -0.5f, 0.25f},
                                .signal_quality = 90}));
    if (version == 2) {
      Odometry o;
      o.time_usec = 1'700'000'000'000'000ULL;
      o.x = 1.25f;
      o.y = -0.5f;
      o.z = -19.75f;
      o.q = {0.5f, 0.5f, -0.5f, 0.5f};
      o.vx = 1;
      o.vy = 2;
      o.vz = 3;
      o.rollspeed = 0.25f;
      o.pitchspeed = -0.25f;
      o.yawspeed = 0.5f;
      for (std::size_t i = 0; i < 21; ++i) {
        o.pose_covariance[i] = 1.5f + static_cast<float>(i);
        o.velocity_covariance[i] = -0.5f - static_cast<float>(i);
      }
      o.frame_id = 20;
      o.child_frame_id = 12;
      o.reset_counter = 4;
      o.estimator_type = 2;
      o.quality = 87;
      put(w.encode(o));
    }
  }
  tlog.commit();
  std::printf("wrote %lld frames\n", static_cast<long long>(tlog.frames()));
  return 0;
}

/// `evalt live` against the node autopilot: the estimates it received, and the live trace
/// against an offline run of the same flight.
int check_live(const char* live_path, const char* offline_path, const char* received_path) {
  const std::vector<TraceRow> live = read_trace_csv(live_path), offline = read_trace_csv(offline_path);
  std::map<std::int64_t, double> live_altitude;
  for (const TraceRow& r : live) {
    if (r.state == AltitudeState::fresh && r.altitude_m) live_altitude[r.t_us] = *r.altitude_m;
  }
  int fresh = 0, matched = 0;
  double worst = 0;
  for (const TraceRow& r : offline) {
    if (r.state != AltitudeState::fresh || !r.altitude_m) continue;
    ++fresh;
    const auto it = live_altitude.find(r.t_us);
    if (it == live_altitude.end()) continue;
    ++matched;
    worst = std::max(worst, std::abs(it->second - *r.altitude_m) / *r.altitude_m);
  }
  int received = 0;
  std::ifstream in(received_path);
  for (std::string line; std::getline(in, line);) {
    if (Json::parse(line).at("name") == "DISTANCE_SENSOR") ++received;
  }
  std::printf(
      "offline %d estimates; live %zu, %d at the same slices, within %.3f %% of them; the autopilot received %d "
      "(%.1f %%)\n",
      fresh, live_altitude.size(), matched, 100 * worst, received, 100.0 * received / std::max(fresh, 1));
  if (received < 0.95 * fresh) fail("the autopilot received under 95 % of the estimates");
  if (matched < 0.95 * fresh) fail("under 95 % of the offline estimates have a live one at the same slice");
  if (worst > 0.01) fail("a live estimate differs from the offline one by more than 1 %");
  return failures == 0 ? 0 : 1;
}

int check_all(const char* tlog_path, const char* decoded_path) {
  const std::vector<TlogRecord> records = compare_records(tlog_path, decoded_path);
  std::printf("%zu frames of every message, decoded by node-mavlink as here; %d differences\n", records.size(),
              failures);
  return failures == 0 ? 0 : 1;
}

int check_tlog(const char* tlog_path, const char* decoded_path, const char* trace_path, const char* telemetry_path) {
  const std::vector<TlogRecord> records = compare_records(tlog_path, decoded_path);
  int distance = 0, odometry = 0, heartbeats = 0;
  std::vector<DistanceSensor> ranges;
  std::vector<Odometry> heights;
  for (std::size_t i = 0; i < records.size(); ++i) {
    const TlogRecord& r = records[i];
    if (r.frame.header.sequence != static_cast<std::uint8_t>(i))
      fail("record " + std::to_string(i) + ": sequence number out of order");
    if (const auto d = decode<DistanceSensor>(r.frame)) ranges.push_back(*d), ++distance;
    if (const auto o = decode<Odometry>(r.frame)) heights.push_back(*o), ++odometry;
    if (decode<Heartbeat>(r.frame)) ++heartbeats;
  }
  // Against the trace: one message of each per fresh slice, in order, with its altitude.
  const std::vector<TraceRow> trace = read_trace_csv(trace_path);
  const std::vector<TelemetrySample> telemetry = read_telemetry_csv(telemetry_path);
  std::vector<const TraceRow*> fresh;
  for (const TraceRow& row : trace) {
    if (row.state == AltitudeState::fresh && row.altitude_m) fresh.push_back(&row);
  }
  if (fresh.size() != ranges.size() || fresh.size() != heights.size()) {
    fail(std::to_string(fresh.size()) + " fresh slices, " + std::to_string(ranges.size()) + " DISTANCE_SENSOR, " +
         std::to_string(heights.size()) + " ODOMETRY");
  }
  std::size_t telemetry_i = 0;
  for (std::size_t i = 0; i < std::min({fresh.size(), ranges.size(), heights.size()}); ++i) {
    const TraceRow& row = *fresh[i];
    const double h = *row.altitude_m;
    const std::string where = "estimate " + std::to_string(i) + " at " + std::to_string(row.t_us) + " us";
    if (heights[i].time_usec != static_cast<std::uint64_t>(row.t_us)) fail(where + ": ODOMETRY time differs");
    if (std::abs(heights[i].z + h) > 1e-6 * h) fail(where + ": ODOMETRY z " + std::to_string(heights[i].z));
    if (row.altitude_sigma_m) {
      const double var = *row.altitude_sigma_m * *row.altitude_sigma_m;
      if (std::abs(heights[i].pose_covariance[11] - var) > 1e-3 * var) fail(where + ": ODOMETRY variance differs");
    }
    // The range along the body's down axis, from the telemetry's attitude where the estimate
    // took it: halfway from the previous slice's mid-time to this one's (the flow's interval).
    const auto k = static_cast<std::size_t>(fresh[i] - trace.data());
    const std::int64_t t_attitude = k > 0 ? trace[k - 1].t_us + (row.t_us - trace[k - 1].t_us) / 2 : row.t_us;
    while (telemetry_i + 1 < telemetry.size() && telemetry[telemetry_i + 1].t <= t_attitude) ++telemetry_i;
    const TelemetrySample& a = telemetry[telemetry_i];
    const TelemetrySample& b = telemetry[std::min(telemetry_i + 1, telemetry.size() - 1)];
    const double u = b.t > a.t ? static_cast<double>(t_attitude - a.t) / static_cast<double>(b.t - a.t) : 0;
    const double roll = a.roll + u * (b.roll - a.roll), pitch = a.pitch + u * (b.pitch - a.pitch);
    const double range_cm = 100 * h / (std::cos(roll) * std::cos(pitch));
    if (std::abs(ranges[i].current_distance - range_cm) > 1.0) {
      fail(where + ": DISTANCE_SENSOR " + std::to_string(ranges[i].current_distance) + " cm, the trace's altitude " +
           std::to_string(100 * h) + " cm tilted to " + std::to_string(range_cm));
    }
  }
  const double span_s = trace.empty() ? 0 : static_cast<double>(trace.back().t_us - trace.front().t_us) * 1e-6;
  if (heartbeats < static_cast<int>(span_s) - 1 || heartbeats > static_cast<int>(span_s) + 2)
    fail(std::to_string(heartbeats) + " heartbeats over " + std::to_string(span_s) + " s");
  std::printf(
      "%zu frames (%d DISTANCE_SENSOR, %d ODOMETRY, %d HEARTBEAT) decoded by node-mavlink as here; %zu fresh "
      "slices; %d differences\n",
      records.size(), distance, odometry, heartbeats, fresh.size(), failures);
  return failures == 0 ? 0 : 1;
}

}  // namespace
}  // namespace evalt::mavlink

int main(int argc, char** argv) {
  try {
    const std::string mode = argc > 1 ? argv[1] : "";
    if (mode == "frames" && argc == 4) return evalt::mavlink::check_frames(argv[2], argv[3]);
    if (mode == "tlog" && argc == 6) return evalt::mavlink::check_tlog(argv[2], argv[3], argv[4], argv[5]);
    if (mode == "write-all" && argc == 3) return evalt::mavlink::write_all(argv[2]);
    if (mode == "live" && argc == 5) return evalt::mavlink::check_live(argv[2], argv[3], argv[4]);
    if (mode == "all" && argc == 4) return evalt::mavlink::check_all(argv[2], argv[3]);
    std::fprintf(stderr, "usage: %s frames OUT.bin OUT.json | tlog RUN.tlog DECODED.jsonl TRACE.csv TELEMETRY.csv\n",
                 argv[0]);
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  }
}
