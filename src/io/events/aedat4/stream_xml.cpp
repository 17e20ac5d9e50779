#include "stream_xml.hpp"

#include <charconv>
#include <map>

namespace evalt::aedat4 {
namespace {

std::string unescape(std::string_view s) {
  std::string out;
  out.reserve(s.size());
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] != '&') {
      out += s[i];
      continue;
    }
    static constexpr std::pair<std::string_view, char> entities[] = {
        {"&amp;", '&'}, {"&lt;", '<'}, {"&gt;", '>'}, {"&quot;", '"'}, {"&apos;", '\''}};
    bool matched = false;
    for (const auto& [name, c] : entities) {
      if (s.substr(i, name.size()) == name) {
        out += c;
        i += name.size() - 1;
        matched = true;
        break;
      }
    }
    if (!matched) out += '&';
  }
  return out;
}

std::string escape(std::string_view s) {
  std::string out;
  for (const char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

/// Value of attribute `name` inside a tag's text, e.g. name="0".
std::optional<std::string> attribute(std::string_view tag, std::string_view name) {
  std::size_t pos = 0;
  while ((pos = tag.find(name, pos)) != std::string_view::npos) {
    const bool starts = pos == 0 || tag[pos - 1] == ' ' || tag[pos - 1] == '\t' || tag[pos - 1] == '\n';
    std::size_t p = pos + name.size();
    while (p < tag.size() && tag[p] == ' ') ++p;
    if (starts && p < tag.size() && tag[p] == '=') {
      ++p;
      while (p < tag.size() && tag[p] == ' ') ++p;
      if (p >= tag.size() || (tag[p] != '"' && tag[p] != '\'')) return std::nullopt;
      const char quote = tag[p];
      const std::size_t end = tag.find(quote, p + 1);
      if (end == std::string_view::npos) return std::nullopt;
      return unescape(tag.substr(p + 1, end - p - 1));
    }
    pos += name.size();
  }
  return std::nullopt;
}

bool parse_int(const std::string& s, int& v) {
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  return ec == std::errc{} && p == s.data() + s.size();
}

}  // namespace

std::optional<std::vector<Aedat4Stream>> parse_stream_xml(std::string_view xml) {
  std::vector<std::string> stack;  // names of the open <node> elements
  std::map<int, Aedat4Stream> streams;
  std::size_t pos = 0;
  while ((pos = xml.find('<', pos)) != std::string_view::npos) {
    const std::size_t close = xml.find('>', pos);
    if (close == std::string_view::npos) return std::nullopt;
    const std::string_view tag = xml.substr(pos + 1, close - pos - 1);
    pos = close + 1;
    if (tag.empty() || tag.front() == '?' || tag.front() == '!') continue;
    if (tag.starts_with("/node")) {
      if (stack.empty()) return std::nullopt;
      stack.pop_back();
      continue;
    }
    if (tag.starts_with("node")) {
      const bool self_closing = tag.back() == '/';
      if (!self_closing) stack.push_back(attribute(tag, "name").value_or(""));
      continue;
    }
    if (!tag.starts_with("attr")) continue;
    const auto key = attribute(tag, "key");
    const std::size_t end = xml.find("</attr>", pos);
    if (!key || end == std::string_view::npos) return std::nullopt;
    const std::string value = unescape(xml.substr(pos, end - pos));
    pos = end + 7;
    // Where is this attribute? In a stream node (parent "outInfo", numeric name) or its "info".
    int id = 0;
    const std::size_t depth = stack.size();
    bool in_stream = false, in_info = false;
    if (depth >= 2 && stack[depth - 2] == "outInfo" && parse_int(stack[depth - 1], id)) in_stream = true;
    if (depth >= 3 && stack[depth - 3] == "outInfo" && stack[depth - 1] == "info" && parse_int(stack[depth - 2], id)) {
      in_info = true;
    }
    if (!in_stream && !in_info) continue;
    Aedat4Stream& s = streams[id];
    s.id = id;
    int number = 0;
    if (in_stream && *key == "typeIdentifier") s.type = value;
    if (in_stream && *key == "originalOutputName") s.name = value;
    if (in_info && *key == "sizeX" && parse_int(value, number)) s.resolution.width = number;
    if (in_info && *key == "sizeY" && parse_int(value, number)) s.resolution.height = number;
    if (in_info && *key == "source") s.source = value;
  }
  std::vector<Aedat4Stream> out;
  for (auto& [id, s] : streams) out.push_back(std::move(s));
  return out;
}

std::string make_stream_xml(const std::vector<Aedat4Stream>& streams, Aedat4Compression compression) {
  static constexpr std::string_view names[] = {"NONE", "LZ4", "LZ4_HIGH", "ZSTD", "ZSTD_HIGH"};
  const std::string_view comp = names[static_cast<int>(compression)];
  std::string x = "<dv version=\"2.0\">\n    <node name=\"outInfo\" path=\"/mainloop/Recorder/outInfo/\">\n";
  for (const auto& s : streams) {
    const std::string id = std::to_string(s.id);
    const std::string path = "/mainloop/Recorder/outInfo/" + id + "/";
    const auto attr = [&](int indent, std::string_view key, std::string_view type, std::string_view value) {
      x += std::string(static_cast<std::size_t>(indent), ' ') + "<attr key=\"" + std::string(key) + "\" type=\"" +
           std::string(type) + "\">" + escape(value) + "</attr>\n";
    };
    x += "        <node name=\"" + id + "\" path=\"" + path + "\">\n";
    attr(12, "compression", "string", comp);
    attr(12, "originalModuleName", "string", "evalt");
    attr(12, "originalOutputName", "string", s.name);
    attr(12, "typeIdentifier", "string", s.type);
    x += "            <node name=\"info\" path=\"" + path + "info/\">\n";
    if (s.resolution.width > 0) {
      attr(16, "sizeX", "int", std::to_string(s.resolution.width));
      attr(16, "sizeY", "int", std::to_string(s.resolution.height));
    }
    attr(16, "source", "string", s.source);
    attr(16, "tsOffset", "long", "0");
    x += "            </node>\n        </node>\n";
  }
  x += "    </node>\n</dv>\n";
  return x;
}

}  // namespace evalt::aedat4
