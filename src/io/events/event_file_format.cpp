#include "evalt/io/events/event_file_format.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <cstdio>
#include <fstream>
#include <string>
#include <system_error>

#include "evalt/core/error.hpp"

namespace evalt {

namespace fs = std::filesystem;

namespace {

/// The first `n` bytes of `bytes` as `\xNN` each: what a message quotes of a binary file.
std::string hex_bytes(std::string_view bytes, std::size_t n) {
  std::string out;
  for (const char c : bytes.substr(0, n)) {
    char code[8];
    std::snprintf(code, sizeof code, "\\x%02x", static_cast<unsigned>(static_cast<unsigned char>(c)));
    out += code;
  }
  return out;
}

std::string lowercase_extension(const fs::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext;
}

/// The first line of `head` without its line end (the magic lines are short).
std::string_view first_line(std::string_view head) {
  const std::size_t end = head.find_first_of("\r\n");
  return head.substr(0, std::min(end, std::size_t{80}));
}

EventFileFormat detect_folder(const fs::path& path) {
  std::error_code ec;
  if (fs::is_regular_file(path / "metadata.yaml", ec)) return EventFileFormat::ros2_sqlite;
  throw InputError(path.string(),
                   "is a folder, but no ROS 2 bag (it has no metadata.yaml): give an event file, or a flight folder "
                   "with --flight");
}

}  // namespace

std::string_view to_string(EventFileFormat format) noexcept {
  switch (format) {
    case EventFileFormat::text: return "text";
    case EventFileFormat::aedat4: return "aedat4";
    case EventFileFormat::jaer_aedat: return "jaer-aedat";
    case EventFileFormat::prophesee_raw: return "prophesee-raw";
    case EventFileFormat::prophesee_dat: return "prophesee-dat";
    case EventFileFormat::ros1_bag: return "ros1-bag";
    case EventFileFormat::mcap: return "mcap";
    case EventFileFormat::ros2_sqlite: return "ros2-sqlite";
  }
  return "unknown";
}

EventFileFormat detect_event_file_format(const fs::path& path) {
  const std::string name = path.string();
  std::error_code ec;
  const auto type = fs::status(path, ec).type();
  if (type == fs::file_type::directory) return detect_folder(path);
  if (type == fs::file_type::character || type == fs::file_type::block) {
    throw InputError(name, std::string(type == fs::file_type::character ? "a character" : "a block") +
                               " device, not an event file or a PX4 log (.ulg): give a regular file");
  }
  // A damaged AEDAT4 file keeps its name: its reader says what is wrong with its magic.
  if (lowercase_extension(path) == ".aedat4") return EventFileFormat::aedat4;
  if (type != fs::file_type::regular) return EventFileFormat::text;  // a pipe: only text streams
  std::array<char, 4096> buffer{};
  std::ifstream in(path, std::ios::binary);
  in.read(buffer.data(), static_cast<std::streamsize>(buffer.size()));
  const std::string_view head(buffer.data(), static_cast<std::size_t>(std::max<std::streamsize>(in.gcount(), 0)));
  const auto refuse = [&](const std::string& what) { throw InputError(name, InputError::Unit::byte, 0, what); };

  if (head.starts_with(std::string_view("ULog\x01\x12\x35", 7))) {
    refuse("a PX4 ULog (it starts " + hex_bytes(head, 7) + ", ULog's magic), not an event file: name it .ulg to read it as one");
  }
  if (head.starts_with("#!AER-DAT4")) return EventFileFormat::aedat4;
  if (head.starts_with("#!AER-DAT2.0") || head.starts_with("#!AER-DAT3.1")) return EventFileFormat::jaer_aedat;
  if (head.starts_with("#!AER-DAT")) {
    refuse("an AEDAT file of version '" + std::string(first_line(head).substr(9)) +
           "': evalt reads AEDAT 2.0, 3.1 and 4.0");
  }
  if (head.starts_with("#ROSBAG V2.0\n")) return EventFileFormat::ros1_bag;
  if (head.starts_with("#ROSBAG V")) {
    refuse("a ROS bag of version '" + std::string(first_line(head).substr(9)) + "': evalt reads format 2.0");
  }
  if (head.starts_with(std::string_view("\x89MCAP0\r\n", 8))) return EventFileFormat::mcap;
  if (head.starts_with(std::string_view("SQLite format 3\0", 16))) return EventFileFormat::ros2_sqlite;
  // Prophesee files open with `% ` header lines; DAT names its content in the first one.
  if (head.starts_with("% ")) {
    return first_line(head).find("Data file containing") != std::string_view::npos ? EventFileFormat::prophesee_dat
                                                                                 : EventFileFormat::prophesee_raw;
  }
  // A recording under its format's own name whose first bytes are not that format's: its reader
  // says what is wrong with them, as it does for a damaged AEDAT4 file.
  const std::string ext = lowercase_extension(path);
  if (ext == ".bag") return EventFileFormat::ros1_bag;
  if (ext == ".mcap") return EventFileFormat::mcap;
  if (ext == ".db3") return EventFileFormat::ros2_sqlite;
  if (const auto nul = head.find('\0'); nul != std::string_view::npos) {
    throw InputError(name, InputError::Unit::byte, static_cast<std::int64_t>(nul),
                     "not an event file evalt reads (it starts " + hex_bytes(head, 8) +
                         ": binary, with a NUL byte, and no magic evalt knows)");
  }
  return EventFileFormat::text;
}

void check_topics_are_for_a_bag(EventFileFormat format, std::string_view events_topic, std::string_view imu_topic,
                                std::string_view pose_topic) {
  if (format == EventFileFormat::ros1_bag || format == EventFileFormat::mcap || format == EventFileFormat::ros2_sqlite)
    return;
  if (!events_topic.empty() || !imu_topic.empty() || !pose_topic.empty()) {
    throw ConfigError("topics are chosen in ROS bags only, and this recording is " + std::string(to_string(format)));
  }
}

}  // namespace evalt
