#include <algorithm>
#include <array>
#include <cctype>
#include <cstdio>
#include <fstream>
#include <string>
#include <system_error>

#include <nlohmann/json.hpp>

#include "evalt/core/error.hpp"
#include "evalt/mavlink/messages.hpp"
#include "evalt/mavlink/tlog.hpp"

namespace evalt::mavlink {
namespace {

/// One record read as it is: its time stamp, and its frame's bytes when a whole frame follows.
struct RawRecord {
  std::uint64_t t = 0;
  std::size_t length = 0;  // of the frame
  std::array<std::uint8_t, max_frame_bytes> frame{};
};

/// Reads the record at the stream's position: empty at the end of the file, else why it is
/// none ("" when it is one).
std::optional<std::string> read_record(std::istream& in, RawRecord& r) {
  std::array<std::uint8_t, 8> stamp{};
  in.read(reinterpret_cast<char*>(stamp.data()), 8);
  if (in.gcount() == 0) return std::nullopt;
  if (in.gcount() < 8) return "the file ends inside a record's time stamp";
  r.t = 0;
  for (const std::uint8_t b : stamp) r.t = (r.t << 8) | b;
  if (r.t > static_cast<std::uint64_t>(INT64_MAX)) return "a time stamp beyond 2^63 us";
  in.read(reinterpret_cast<char*>(r.frame.data()), 3);
  if (in.gcount() < 3) return "the file ends inside a frame's header";
  const std::optional<std::size_t> length = frame_length(std::span(r.frame).first(3));
  if (!length || *length == 0) return "no MAVLink start byte (0xFD or 0xFE) after the time stamp";
  in.read(reinterpret_cast<char*>(r.frame.data() + 3), static_cast<std::streamsize>(*length - 3));
  if (static_cast<std::size_t>(in.gcount()) < *length - 3) return "the file ends inside a frame";
  r.length = *length;
  return std::string();
}

std::uint32_t message_id(const RawRecord& r) {
  return r.frame[0] == stx_v2 ? static_cast<std::uint32_t>(r.frame[7] | (r.frame[8] << 8) | (r.frame[9] << 16))
                              : r.frame[5];
}

/// True when the record's bytes are exactly one good frame.
bool good_frame(const RawRecord& r) {
  FrameParser parser(crc_extra_of);
  int frames = 0;
  const auto count = [&](const Frame&) { ++frames; };
  parser.push(std::span(r.frame).first(r.length), count);
  parser.finish(count);
  return frames == 1 && parser.stats().skipped_bytes == 0;
}

std::string name_of(std::uint32_t id) {
  const std::string_view name = message_name(id);
  return name.empty() ? "message " + std::to_string(id) : std::string(name);
}

}  // namespace

bool looks_like_tlog(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  if (ext == ".tlog") return true;
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) return false;  // a device or FIFO is not sniffed
  std::ifstream in(path, std::ios::binary);
  RawRecord r;
  const std::optional<std::string> why = read_record(in, r);
  return why && why->empty() && crc_extra_of(message_id(r)) && good_frame(r);
}

TlogInfo describe_tlog(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string(), "cannot open the telemetry log");
  TlogInfo info;
  RawRecord r;
  std::int64_t offset = 0;
  for (;;) {
    const std::optional<std::string> why = read_record(in, r);
    if (!why) break;
    if (!why->empty()) {
      info.damaged_at = offset;
      info.damage = *why;
      break;
    }
    const auto t = static_cast<std::int64_t>(r.t);
    if (info.records == 0) info.first_us = t;
    if (info.records > 0 && t < info.last_us) ++info.backwards;
    info.first_us = std::min(info.first_us, t);
    info.last_us = std::max(info.last_us, t);
    ++info.records;
    const std::uint32_t id = message_id(r);
    if (!crc_extra_of(id)) {
      ++info.unknown;
      ++info.messages[id];
    } else if (good_frame(r)) {
      ++info.messages[id];
    } else {
      ++info.bad_checksums;
    }
    offset += static_cast<std::int64_t>(8 + r.length);
  }
  std::error_code ec;
  info.bytes = static_cast<std::int64_t>(std::filesystem::file_size(path, ec));
  return info;
}

std::string tlog_info_text(const std::string& name, const TlogInfo& info) {
  char line[256];
  std::string text = "file:        " + name + "\nformat:      tlog (MAVLink telemetry log)\n";
  std::snprintf(line, sizeof line, "records:     %lld (%lld bad checksums, %lld of messages evalt does not know)\n",
                static_cast<long long>(info.records), static_cast<long long>(info.bad_checksums),
                static_cast<long long>(info.unknown));
  text += line;
  if (info.records > 0) {
    std::snprintf(line, sizeof line, "time:        %lld .. %lld us (%.6f s)%s\n", static_cast<long long>(info.first_us),
                  static_cast<long long>(info.last_us), static_cast<double>(info.last_us - info.first_us) * 1e-6,
                  info.backwards > 0 ? ", some records out of order" : "");
    text += line;
  }
  for (const auto& [id, count] : info.messages) {
    std::snprintf(line, sizeof line, "message:     %s (%u): %lld\n", name_of(id).c_str(), id,
                  static_cast<long long>(count));
    text += line;
  }
  if (info.damaged_at >= 0) {
    text += "damaged:     at byte " + std::to_string(info.damaged_at) + ": " + info.damage + " (not read further)\n";
  }
  return text;
}

std::string tlog_info_json(const std::string& name, const TlogInfo& info) {
  nlohmann::ordered_json j;
  j["file"] = name;
  j["format"] = "tlog";
  j["bytes"] = info.bytes;
  j["records"] = info.records;
  j["bad_checksums"] = info.bad_checksums;
  j["unknown_messages"] = info.unknown;
  j["first_t_us"] = info.records > 0 ? nlohmann::ordered_json(info.first_us) : nlohmann::ordered_json();
  j["last_t_us"] = info.records > 0 ? nlohmann::ordered_json(info.last_us) : nlohmann::ordered_json();
  j["out_of_order"] = info.backwards;
  j["messages"] = nlohmann::ordered_json::array();
  for (const auto& [id, count] : info.messages) {
    const std::string_view known = message_name(id);
    j["messages"].push_back({{"id", id},
                             {"name", known.empty() ? nlohmann::ordered_json() : nlohmann::ordered_json(known)},
                             {"frames", count}});
  }
  j["damaged_at"] = info.damaged_at >= 0 ? nlohmann::ordered_json(info.damaged_at) : nlohmann::ordered_json();
  j["damage"] = info.damage.empty() ? nlohmann::ordered_json() : nlohmann::ordered_json(info.damage);
  return j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
}

}  // namespace evalt::mavlink
