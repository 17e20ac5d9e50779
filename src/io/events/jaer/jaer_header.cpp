#include "jaer_header.hpp"

#include <algorithm>
#include <cctype>
#include <string_view>

#include "evalt/core/error.hpp"

namespace evalt::jaer {
namespace {

constexpr std::size_t max_line_bytes = 1u << 20;  // jAER's preference dump has short lines

std::string lower(std::string_view s) {
  std::string out(s);
  std::transform(out.begin(), out.end(), out.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return out;
}
std::string upper(std::string_view s) {
  std::string out(s);
  std::transform(out.begin(), out.end(), out.begin(), [](unsigned char c) { return char(std::toupper(c)); });
  return out;
}
std::string_view trimmed(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}
}  // namespace

std::string shown(std::string_view s) {
  std::string out;
  for (const char c : s.substr(0, 200)) {
    const auto u = static_cast<unsigned char>(c);
    if (u >= 0x20 && u < 0x7f) {
      out += c;
    } else {
      static constexpr char hex[] = "0123456789abcdef";
      out += "\\x";
      out += hex[u >> 4];
      out += hex[u & 15];
    }
  }
  if (s.size() > 200) out += "...";
  return out;
}

namespace {

// The number after the '>' that follows `key` in `line` (an XML attribute value); -1 if none.
int xml_number_after(std::string_view line, std::string_view key) {
  const auto at = line.find(key);
  if (at == std::string_view::npos) return -1;
  auto gt = line.find('>', at);
  if (gt == std::string_view::npos) return -1;
  int value = 0, digits = 0;
  for (std::size_t i = gt + 1; i < line.size() && std::isdigit(static_cast<unsigned char>(line[i])) && digits < 6;
       ++i) {
    value = value * 10 + (line[i] - '0');
    ++digits;
  }
  return digits > 0 ? value : -1;
}

}  // namespace

JaerChip chip_of_class(const std::string& chip_class) {
  const auto dot = chip_class.rfind('.');
  const std::string simple = lower(dot == std::string::npos ? chip_class : chip_class.substr(dot + 1));
  if (simple.rfind("davis240", 0) == 0) return JaerChip::davis240;
  if (simple.rfind("davis346", 0) == 0) return JaerChip::davis346;
  return JaerChip::from_file;
}

cv::Size size_of_chip(JaerChip chip) {
  switch (chip) {
    case JaerChip::davis240:
      return {240, 180};
    case JaerChip::davis346:
      return {346, 260};
    case JaerChip::from_file:
      break;
  }
  return {0, 0};
}

cv::Size size_of_device(const std::string& device) {
  // libcaer names its devices by sensor; the longer names first, as DAVIS128 is not DAVIS1280.
  struct Known {
    std::string_view prefix;
    cv::Size size;
  };
  static const Known known[] = {{"DAVIS346", {346, 260}}, {"DAVIS240", {240, 180}}, {"DAVIS640", {640, 480}},
                                {"DAVIS208", {208, 192}}, {"DAVIS128", {128, 128}}, {"DVS128", {128, 128}}};
  const std::string name = upper(trimmed(device));
  for (const Known& k : known)
    if (name.rfind(k.prefix, 0) == 0) return k.size;
  return {0, 0};
}

JaerHeader read_header(BlockReader& in, const std::string& name) {
  JaerHeader header;
  auto fail = [&](std::int64_t at, const std::string& message) {
    throw InputError(name, InputError::Unit::byte, at, message);
  };
  bool first = true, ended = false;
  std::string line;
  while (!ended) {
    const std::size_t have = in.fill(1);
    if (have == 0 || in.data()[0] != '#') {
      if (first) fail(0, "not an AEDAT 2.0 or 3.1 file: it does not begin with '#!AER-DAT'");
      if (header.version == JaerAedatVersion::v3_1)
        fail(in.offset(), have == 0 ? "truncated file: the header ends without '#!END-HEADER'"
                                    : "the AEDAT 3.1 header is not ended by '#!END-HEADER'");
      break;  // 2.0: the records begin at the first byte that is not '#'
    }
    const std::int64_t line_at = in.offset();
    std::size_t end = 0;
    for (;;) {
      const std::uint8_t* p = in.data();
      const auto* nl = static_cast<const std::uint8_t*>(std::memchr(p, '\n', in.available()));
      if (nl != nullptr) {
        end = static_cast<std::size_t>(nl - p);
        break;
      }
      if (in.available() > max_line_bytes) fail(line_at, "a header line longer than 1 MiB: not an AEDAT header");
      const std::size_t before = in.available();
      if (in.fill(before + 1) == before) {
        if (in.read_failed()) fail(in.offset() + static_cast<std::int64_t>(before), "read error");
        fail(line_at, "truncated file: the header line '" +
                          shown(std::string_view(reinterpret_cast<const char*>(in.data()), before)) + "' is not ended");
      }
    }
    if (end > max_line_bytes) fail(line_at, "a header line longer than 1 MiB: not an AEDAT header");
    line.assign(reinterpret_cast<const char*>(in.data()), end);
    in.consume(end + 1);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (first) {
      first = false;
      if (line == "#!AER-DAT2.0") {
        header.version = JaerAedatVersion::v2_0;
      } else if (line == "#!AER-DAT3.1") {
        header.version = JaerAedatVersion::v3_1;
      } else if (line.rfind("#!AER-DAT", 0) == 0) {
        fail(0, "AEDAT version '" + shown(line.substr(9)) + "' is not read here (AEDAT 2.0 and 3.1 are; " +
                    "AEDAT 4.0 has its own reader)");
      } else {
        fail(0, "not an AEDAT 2.0 or 3.1 file: the first line is '" + shown(line) + "', not '#!AER-DAT2.0'");
      }
      continue;
    }
    const std::string_view text(line);
    if (header.version == JaerAedatVersion::v2_0) {
      const auto at = text.find("AEChip:");
      if (at != std::string_view::npos && trimmed(text.substr(1, at - 1)).empty() && header.chip_class.empty()) {
        header.chip_class = std::string(trimmed(text.substr(at + 7)));
        header.chip_line_offset = line_at;
      }
      continue;
    }
    if (text == "#!END-HEADER") {
      ended = true;
    } else if (text.rfind("#Format:", 0) == 0) {
      const std::string format(trimmed(text.substr(8)));
      if (format != "RAW") fail(line_at, "AEDAT 3.1 format '" + shown(format) + "' is not read here (only RAW is)");
    } else if (text.rfind("#Source ", 0) == 0) {
      const auto colon = text.find(':');
      int id = -1;
      if (colon != std::string_view::npos && colon > 8 && colon - 8 <= 5) {
        id = 0;
        for (std::size_t i = 8; i < colon; ++i) {
          if (!std::isdigit(static_cast<unsigned char>(text[i]))) {
            id = -1;
            break;
          }
          id = id * 10 + (text[i] - '0');
        }
      }
      if (id < 0 || id > 32767) fail(line_at, "a source line '" + shown(text) + "' without a source number");
      header.sources.push_back({id, std::string(trimmed(text.substr(colon + 1))), line_at});
    } else if (const int w = xml_number_after(text, "\"dvsSizeX\""); w > 0) {
      // A polarity event's x and y are 15 bits: a larger sensor is no libcaer camera.
      if (w > 32768) fail(line_at, "dvsSizeX " + std::to_string(w) + " is over the 32768 an AEDAT 3.1 event holds");
      header.declared_size.width = w;
    } else if (const int h = xml_number_after(text, "\"dvsSizeY\""); h > 0) {
      if (h > 32768) fail(line_at, "dvsSizeY " + std::to_string(h) + " is over the 32768 an AEDAT 3.1 event holds");
      header.declared_size.height = h;
    }
  }
  header.end_offset = in.offset();
  return header;
}

}  // namespace evalt::jaer
