#include "evalt/io/logs/ulog.hpp"

#include <algorithm>
#include <array>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <limits>
#include <set>
#include <system_error>
#include <unordered_map>
#include <utility>

#include "evalt/core/error.hpp"
#include "io/binary_file.hpp"
#include "io/logs/ulog_fields.hpp"

namespace evalt {
namespace {

constexpr std::array<std::uint8_t, 7> magic = {0x55, 0x4c, 0x6f, 0x67, 0x01, 0x12, 0x35};
constexpr std::array<std::uint8_t, 8> sync_magic = {0x2F, 0x73, 0x13, 0x20, 0x25, 0x0C, 0xBB, 0x12};
constexpr std::int64_t header_bytes = 16;
constexpr std::int64_t message_header_bytes = 3;
constexpr int max_nesting = 32;
// Real logs hold a few hundred formats of a few hundred fields; hostile ones are refused.
constexpr std::size_t max_fields = 1 << 18;
constexpr std::size_t max_name_bytes = std::size_t{32} << 20;
constexpr std::size_t max_formats = 16384;
constexpr std::size_t max_format_text = std::size_t{4} << 20;
constexpr std::size_t max_info_values = 4096;
constexpr std::size_t max_multi_info_text = std::size_t{16} << 20;

using namespace ulog_detail;  // the field types and declarations (io/ulog_fields.hpp)

}  // namespace

struct UlogReader::State {
  std::string name;
  std::FILE* file = nullptr;
  std::int64_t size = 0;
  std::uint8_t version = 0;
  std::int64_t start_time = 0;

  // The read buffer: bytes [buffer_start, buffer_start + buffer.size()) of the file.
  std::vector<std::uint8_t> buffer;
  std::int64_t buffer_start = 0;
  std::size_t buffer_used = 0;
  std::int64_t at = 0;  // the next message's offset

  // Where the data section's pieces end: the appended offsets, then the file's end.
  std::vector<std::int64_t> segment_ends;
  std::size_t segment = 0;
  bool appended = false;

  /// A format as its message declares it: fields are views into `format_text`.
  struct Declared {
    std::vector<FieldDecl> fields;
    std::int64_t offset = 0;  // of its 'F' message
  };
  std::map<std::string, Declared, std::less<>> declared;
  std::vector<std::string_view> declaration_order;  // views into `format_text`
  std::vector<std::unique_ptr<std::string>> format_text;
  /// A checked format's size in bytes, and how many levels of formats it spans (1: only
  /// primitive fields); size 0 while it is being checked.
  struct Sized {
    std::uint32_t size = 0;
    int height = 0;
  };
  std::map<std::string, Sized, std::less<>> sizes;
  std::map<std::string, UlogFormat, std::less<>> formats;
  std::map<std::uint16_t, UlogSubscription> subscriptions;
  /// Per subscription: the last raw timestamp and, for narrow types, the wraps counted.
  struct Clock {
    std::uint64_t last_raw = 0, epoch = 0;
    std::int64_t last = 0;
    bool any = false;
  };
  std::map<std::uint16_t, Clock> clocks;
  std::int64_t out_of_order = 0, time_jumps = 0;
  /// The latest time of the data read, over every topic; to begin with the header's start
  /// time, unless the header says 0 (then the first data message sets it).
  std::optional<std::int64_t> log_time;
  bool skip_message = false;
  std::size_t field_budget = max_fields, name_budget = max_name_bytes, format_text_bytes = 0, multi_info_bytes = 0;
  std::set<std::string, std::less<>> info_names;
  std::map<std::uint16_t, const UlogField*> timestamp_field;
  std::vector<UlogValue> info, multi_info, parameters;
  /// Looks a `std::string` key up by a view, without a copy.
  struct NameHash {
    using is_transparent = void;
    std::size_t operator()(std::string_view n) const noexcept { return std::hash<std::string_view>{}(n); }
  };
  /// Name to its place in `parameters`: a log may give 16,384 keys, each looked up as it comes.
  std::unordered_map<std::string, std::size_t, NameHash, std::equal_to<>> parameter_index;
  std::int64_t parameters_left_out = 0;
  UlogValue current_value;
  std::string truncation;
  std::int64_t unknown = 0;
  bool in_data = false, ended = false;

  ~State() {
    if (file != nullptr) std::fclose(file);
  }

  [[noreturn]] void fail(std::int64_t offset, const std::string& message) const {
    throw InputError(name, InputError::Unit::byte, offset, message);
  }

  /// Makes bytes [offset, offset + n) available; false when the file ends first.
  const std::uint8_t* bytes(std::int64_t offset, std::size_t n) {
    if (offset < 0 || offset > size || static_cast<std::int64_t>(n) > size - offset) return nullptr;
    if (offset >= buffer_start &&
        offset + static_cast<std::int64_t>(n) <= buffer_start + static_cast<std::int64_t>(buffer_used)) {
      return buffer.data() + (offset - buffer_start);
    }
    // No more than the file holds: a small log costs no 256 KiB buffer zeroed.
    const auto rest = static_cast<std::size_t>(size - offset);
    const std::size_t want = std::max<std::size_t>(n, std::min<std::size_t>(rest, 256 * 1024));
    if (buffer.size() < want) buffer.resize(want);
    if (std::fseek(file, static_cast<long>(offset), SEEK_SET) != 0)
      fail(offset, std::string("read error: ") + std::strerror(errno));
    const std::size_t got = std::fread(buffer.data(), 1, want, file);
    if (got < n) fail(offset, std::string("read error: ") + std::strerror(errno));
    buffer_start = offset;
    buffer_used = got;
    return buffer.data();
  }

  void open(const std::filesystem::path& path) {
    // A device seeks to 0 and may read without end (/dev/zero): say what it is instead.
    std::error_code ec;
    const auto kind = std::filesystem::status(path, ec).type();
    if (kind == std::filesystem::file_type::character || kind == std::filesystem::file_type::block) {
      throw InputError(name, std::string(kind == std::filesystem::file_type::character ? "a character" : "a block") +
                                 " device, not a ULog file: give a regular file");
    }
    file = io_detail::open_seekable(path, name, size);
    if (size == 0) fail(0, "an empty file, not a ULog file");
    // The magic first: a short file of another kind is no short ULog.
    const std::size_t head = static_cast<std::size_t>(std::min<std::int64_t>(size, header_bytes));
    const std::uint8_t* h = bytes(0, head);
    const std::size_t compared = std::min(head, magic.size());
    if (!std::equal(magic.begin(), magic.begin() + static_cast<std::ptrdiff_t>(compared), h)) {
      std::string found;
      for (std::size_t i = 0; i < compared; ++i) {
        char hex[8];
        std::snprintf(hex, sizeof hex, "\\x%02x", static_cast<unsigned>(h[i]));
        found += hex;
      }
      fail(0, "not a ULog file (bad magic: it starts " + found + ", a ULog \\x55\\x4c\\x6f\\x67\\x01\\x12\\x35)");
    }
    if (head < header_bytes) {
      fail(0, "too short for a ULog file (" + std::to_string(size) + " bytes; its header is 16)");
    }
    version = h[7];
    const auto t = load<std::uint64_t>(h + 8);
    if (t > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max()))
      fail(8, "start timestamp out of range");
    start_time = static_cast<std::int64_t>(t);
    if (start_time > 0) log_time = start_time;
    at = header_bytes;
    segment_ends = {size};
    read_flag_bits();
    read_definitions();
  }

  void read_flag_bits() {
    const std::uint8_t* m = bytes(at, message_header_bytes);
    if (m == nullptr || m[2] != 'B') return;  // logs before the flag bits existed start with formats
    const std::uint16_t n = load<std::uint16_t>(m);
    const std::uint8_t* p = bytes(at + message_header_bytes, n);
    if (p == nullptr) fail(at, "the log ends inside its flag bits");
    if (n < 40) fail(at, "flag bits message of " + std::to_string(n) + " bytes, expected at least 40");
    const std::uint8_t* incompat = p + 8;
    if ((incompat[0] & ~1u) != 0 || std::any_of(incompat + 1, incompat + 8, [](std::uint8_t b) { return b != 0; })) {
      fail(at + message_header_bytes + 8, "incompatible flags this reader does not know: refusing the log");
    }
    const std::int64_t data_start = at + message_header_bytes + n;
    if ((incompat[0] & 1u) != 0) {
      std::vector<std::int64_t> ends;
      for (int i = 0; i < 3; ++i) {
        const auto off = load<std::uint64_t>(p + 16 + 8 * i);
        if (off == 0) continue;
        if (off > static_cast<std::uint64_t>(size) || static_cast<std::int64_t>(off) < data_start ||
            (!ends.empty() && static_cast<std::int64_t>(off) <= ends.back())) {
          fail(at + message_header_bytes + 16 + 8 * i,
               "appended-data offset " + std::to_string(off) + " is outside the log or out of order");
        }
        ends.push_back(static_cast<std::int64_t>(off));
      }
      appended = !ends.empty();
      ends.push_back(size);
      segment_ends = std::move(ends);
    }
    at = data_start;
  }

  /// The end of the piece of the data section `at` is in.
  std::int64_t segment_end() const { return segment_ends[segment]; }

  /// The next whole message's header and payload, moving to the next appended piece where one
  /// ends early; nullptr at the end (with `truncation` set when the log was cut).
  struct Raw {
    std::int64_t offset;
    char type;
    std::span<const std::uint8_t> payload;
  };
  std::optional<Raw> next_raw() {
    for (;;) {
      const std::int64_t end = segment_end();
      if (at >= end) {
        if (segment + 1 < segment_ends.size()) {
          at = segment_ends[segment++];
          continue;
        }
        return std::nullopt;
      }
      const std::uint8_t* m = end - at >= message_header_bytes ? bytes(at, message_header_bytes) : nullptr;
      const std::uint16_t n = m != nullptr ? load<std::uint16_t>(m) : 0;
      if (m == nullptr || n > end - at - message_header_bytes) {
        // Cut off mid-message: the rest of this piece is discarded.
        const std::string what = m == nullptr ? "a message header"
                                              : "a " + std::to_string(n + message_header_bytes) + "-byte '" +
                                                    printable(static_cast<char>(m[2])) + "' message";
        if (segment + 1 < segment_ends.size()) {
          at = segment_ends[segment++];
          continue;
        }
        truncation =
            "byte " + std::to_string(at) + ": the log ends " + std::to_string(end - at) + " bytes into " + what;
        at = end;
        return std::nullopt;
      }
      const auto type = static_cast<char>(m[2]);  // before `bytes` may refill the buffer
      Raw r{at, type, {bytes(at + message_header_bytes, n), n}};
      at += message_header_bytes + n;
      return r;
    }
  }

  static std::string printable(char c) {
    if (c >= 0x20 && c < 0x7f) return std::string(1, c);
    char buf[8];
    std::snprintf(buf, sizeof buf, "\\x%02x", static_cast<unsigned>(static_cast<unsigned char>(c)));
    return buf;
  }

  static bool is_data_section(char type) { return type == 'A' || type == 'L' || type == 'C' || type == 'D'; }

  void read_definitions() {
    for (;;) {
      const std::int64_t before = at;
      const std::size_t segment_before = segment;
      const auto raw = next_raw();
      if (!raw) {
        // No data section: PX4 writes a format before those it nests, so a log cut between
        // them lacks formats without being damaged (it holds no data they would describe).
        check_formats(true);
        return;
      }
      if (is_data_section(raw->type)) {
        at = before;  // the data section starts here
        segment = segment_before;
        in_data = true;
        check_formats(false);
        return;
      }
      UlogMessage unused;
      handle(*raw, unused);
    }
  }

  void declare_format(const Raw& r) {
    auto text = std::make_unique<std::string>(reinterpret_cast<const char*>(r.payload.data()), r.payload.size());
    const std::string_view all(*text);
    const auto colon = all.find(':');
    if (colon == std::string_view::npos || colon == 0) fail(r.offset, "format without 'name:'");
    const std::string_view format_name = all.substr(0, colon);
    std::vector<FieldDecl> fields;
    std::string_view rest = all.substr(colon + 1);
    while (!rest.empty()) {
      const auto semi = rest.find(';');
      const std::string_view decl = rest.substr(0, semi);
      if (!decl.empty()) {
        const auto f = parse_field(decl);
        if (!f) fail(r.offset, "format '" + std::string(format_name) + "': bad field '" + std::string(decl) + "'");
        fields.push_back(*f);
      }
      if (semi == std::string_view::npos) break;
      rest = rest.substr(semi + 1);
    }
    if (fields.empty()) fail(r.offset, "format '" + std::string(format_name) + "' has no fields");
    if (declared.count(format_name) != 0) fail(r.offset, "format '" + std::string(format_name) + "' defined twice");
    format_text_bytes += text->size();
    if (declared.size() >= max_formats || format_text_bytes > max_format_text) {
      fail(r.offset, "more formats than any log holds (" + std::to_string(max_formats) + ", or 4 MiB of them)");
    }
    declared.emplace(std::string(format_name), Declared{std::move(fields), r.offset});
    declaration_order.push_back(format_name);
    format_text.push_back(std::move(text));
    // The format puts every format in the definitions; one in the data section is checked as
    // it comes, with the formats given before it.
    if (in_data) format_size(format_name, 0, false);
  }

  /// Checks every format declared so far, used or not, in file order: damage in a format no
  /// subscription names is still damage. `allow_undefined`: see `format_size`.
  void check_formats(bool allow_undefined) {
    for (const std::string_view f : declaration_order) format_size(f, 0, allow_undefined);
  }

  /// The size and nesting height of the declared format `format_name`, each computed once;
  /// fails, naming the offset of the format at fault, on a circle, a type not defined,
  /// nesting deeper than `max_nesting` or a size no message can hold. `depth`: how many levels
  /// below the format being checked it sits (the recursion stays within `max_nesting`).
  /// `allow_undefined`: a type not defined counts one byte, for a log that ended inside its
  /// definitions (no subscription can come to use the sizes).
  Sized format_size(std::string_view format_name, int depth, bool allow_undefined) {
    const Declared& d = declared.find(format_name)->second;
    const auto too_deep = [&] {
      fail(d.offset, "format '" + std::string(format_name) + "' nests too deep (over " + std::to_string(max_nesting) +
                         " levels)");
    };
    if (const auto it = sizes.find(format_name); it != sizes.end()) {
      if (it->second.size == 0) fail(d.offset, "format '" + std::string(format_name) + "' nests itself");
      if (depth + it->second.height - 1 > max_nesting) too_deep();
      return it->second;
    }
    if (depth > max_nesting) too_deep();
    sizes.emplace(std::string(format_name), Sized{});  // size 0: being checked
    std::uint64_t total = 0;
    int height = 1;
    for (const FieldDecl& f : d.fields) {
      std::uint64_t one = 1;
      if (const Primitive* p = primitive(f.type)) {
        one = p->size;
      } else if (declared.count(f.type) != 0) {
        const Sized child = format_size(f.type, depth + 1, allow_undefined);
        one = child.size;
        height = std::max(height, child.height + 1);
      } else if (!allow_undefined) {
        fail(d.offset,
             "format '" + std::string(format_name) + "': format '" + std::string(f.type) + "' is not defined");
      }
      total += one * std::max<std::uint32_t>(f.array, 1);
      if (total > max_format_bytes) {
        fail(d.offset, "format '" + std::string(format_name) + "' is larger than a message");
      }
    }
    const Sized sized{static_cast<std::uint32_t>(total), height};
    sizes.find(format_name)->second = sized;
    return sized;
  }

  /// Appends a field, within the log's budget: hostile formats must not expand without end.
  void add_field(std::vector<UlogField>& out, UlogField f, std::int64_t offset) {
    if (field_budget == 0 || name_budget < f.name.size()) {
      fail(offset, "the formats expand to more than " + std::to_string(max_fields) + " fields (or field names over " +
                       std::to_string(max_name_bytes >> 20) + " MiB)");
    }
    --field_budget;
    name_budget -= f.name.size();
    out.push_back(std::move(f));
  }

  /// The fields of `decls`, nested formats (already compiled) taken with their own fields.
  void flatten(const std::vector<FieldDecl>& decls, std::vector<UlogField>& out, std::int64_t at) {
    std::uint32_t offset = 0;
    for (const FieldDecl& f : decls) {
      const Primitive* p = primitive(f.type);
      const std::uint32_t count = std::max<std::uint32_t>(f.array, 1);
      const bool padding = f.name.substr(0, 8) == "_padding";
      const auto element = [&](std::uint32_t i) {
        std::string n(f.name);
        if (f.array > 0) n.append("[").append(std::to_string(i)).append("]");
        return n;
      };
      if (p != nullptr) {
        if (!padding && p->type == UlogType::character && f.array > 0) {
          add_field(out, {std::string(f.name), p->type, offset, f.array}, at);
        } else if (!padding) {
          for (std::uint32_t i = 0; i < count; ++i) add_field(out, {element(i), p->type, offset + i * p->size, 1}, at);
        }
        offset += count * p->size;
        continue;
      }
      const UlogFormat& child = formats.find(f.type)->second;
      if (!padding && !child.fields.empty()) {
        for (std::uint32_t i = 0; i < count; ++i) {
          const std::string prefix = element(i) + ".";
          for (const UlogField& c : child.fields) {
            add_field(out, {prefix + c.name, c.type, offset + i * child.size + c.offset, c.count}, at);
          }
        }
      }
      offset += count * child.size;
    }
  }

  /// Compiles `format_name` and every format it nests (checked already: the recursion is no
  /// deeper than `max_nesting`).
  const UlogFormat& compile(std::string_view format_name, std::int64_t offset) {
    if (const auto it = formats.find(format_name); it != formats.end()) return it->second;
    if (declared.count(format_name) == 0) fail(offset, "format '" + std::string(format_name) + "' is not defined");
    const std::uint32_t size = format_size(format_name, 0, false).size;
    const auto& decls = declared.find(format_name)->second.fields;
    for (const FieldDecl& f : decls) {
      if (primitive(f.type) == nullptr) compile(f.type, offset);
    }
    UlogFormat format;
    format.name = std::string(format_name);
    format.size = size;
    format.logged_size = size;
    const FieldDecl& last = decls.back();
    if (last.name.substr(0, 8) == "_padding" && primitive(last.type) != nullptr) {
      format.logged_size -= primitive(last.type)->size * std::max<std::uint32_t>(last.array, 1);
    }
    flatten(decls, format.fields, offset);
    return formats.emplace(format.name, std::move(format)).first->second;
  }

  /// A parameter of the definitions section: a key given twice takes its last value (as PX4
  /// would: a later write replaces the earlier) in the place of its first; keys beyond
  /// `max_ulog_parameters` are counted, not kept.
  void keep_parameter(const UlogValue& v) {
    if (const auto it = parameter_index.find(v.name); it != parameter_index.end()) {
      parameters[it->second] = v;
      return;
    }
    if (parameters.size() >= max_ulog_parameters) {
      ++parameters_left_out;
      return;
    }
    parameter_index.emplace(v.name, parameters.size());
    parameters.push_back(v);
  }

  const UlogValue& value(const Raw& r, std::size_t skip, const char* what) {
    if (r.payload.size() < skip + 1) fail(r.offset, std::string(what) + " message too short");
    const std::size_t key_len = r.payload[skip];
    if (r.payload.size() < skip + 1 + key_len) fail(r.offset, std::string(what) + " key runs past its message");
    const std::string_view key(reinterpret_cast<const char*>(r.payload.data()) + skip + 1, key_len);
    auto v = decode_value(key, r.payload.subspan(skip + 1 + key_len));
    if (!v) fail(r.offset, std::string(what) + " '" + std::string(key) + "': the value does not fit its key");
    current_value = std::move(*v);
    return current_value;
  }

  /// Decodes one message into `m` (data-section messages) or the definitions' state.
  void handle(const Raw& r, UlogMessage& m) {
    m = UlogMessage{};
    m.type = r.type;
    m.offset = r.offset;
    const auto& p = r.payload;
    switch (r.type) {
      case 'B':
        fail(r.offset, "flag bits message after the start of the log");
      case 'F':
        declare_format(r);
        m.kind = UlogMessage::Kind::unknown;
        return;
      case 'I':
      case 'M': {
        m.kind = UlogMessage::Kind::info;
        m.multi = r.type == 'M';
        if (m.multi && p.empty()) fail(r.offset, "multi-information message too short");
        m.is_continued = m.multi && p[0] != 0;
        const UlogValue& v = value(r, m.multi ? 1 : 0, m.multi ? "multi-information" : "information");
        m.value = &v;
        if (!m.multi) {
          // The first value of a key (the format allows one), and only so many keys.
          if (info.size() < max_info_values && info_names.insert(v.name).second) info.push_back(v);
        } else if (multi_info_bytes + v.text.size() > max_multi_info_text) {
          // Beyond what any log needs: not kept.
        } else if (m.is_continued && !multi_info.empty() && multi_info.back().name == v.name) {
          multi_info_bytes += v.text.size();
          multi_info.back().text += v.text;  // a value split over several messages
        } else if (multi_info.size() < max_info_values) {
          multi_info_bytes += v.text.size();
          multi_info.push_back(v);
        }
        return;
      }
      case 'P': {
        m.kind = UlogMessage::Kind::parameter;
        const UlogValue& v = value(r, 0, "parameter");
        if (!in_data) keep_parameter(v);
        m.value = &current_value;
        return;
      }
      case 'Q': {
        m.kind = UlogMessage::Kind::default_parameter;
        if (p.empty()) fail(r.offset, "default parameter message too short");
        m.default_types = p[0];
        value(r, 1, "default parameter");
        m.value = &current_value;
        return;
      }
      case 'A': {
        if (p.size() < 4) fail(r.offset, "subscription message too short");
        UlogSubscription s;
        s.multi_id = p[0];
        s.msg_id = load<std::uint16_t>(p.data() + 1);
        s.topic.assign(reinterpret_cast<const char*>(p.data()) + 3, p.size() - 3);
        if (subscriptions.count(s.msg_id) != 0)
          fail(r.offset, "message id " + std::to_string(s.msg_id) + " subscribed twice");
        s.format = &compile(s.topic, r.offset);
        const UlogField* ts = s.format->find("timestamp");
        if (ts == nullptr || (ts->type != UlogType::uint64 && ts->type != UlogType::uint32 &&
                              ts->type != UlogType::uint16 && ts->type != UlogType::uint8)) {
          fail(r.offset, "subscribed format '" + s.topic + "' has no unsigned timestamp field");
        }
        timestamp_field[s.msg_id] = ts;
        m.kind = UlogMessage::Kind::subscription;
        m.subscription = &subscriptions.emplace(s.msg_id, std::move(s)).first->second;
        return;
      }
      case 'R': {
        if (p.size() < 2) fail(r.offset, "unsubscription message too short");
        const auto it = subscriptions.find(load<std::uint16_t>(p.data()));
        if (it == subscriptions.end()) fail(r.offset, "unsubscription of a message id never subscribed");
        m.kind = UlogMessage::Kind::unsubscription;
        m.subscription = &it->second;
        return;
      }
      case 'D': {
        if (p.size() < 2) fail(r.offset, "data message too short");
        const std::uint16_t id = load<std::uint16_t>(p.data());
        const auto it = subscriptions.find(id);
        if (it == subscriptions.end())
          fail(r.offset, "data for message id " + std::to_string(id) + ", never subscribed");
        const UlogFormat& f = *it->second.format;
        const std::size_t n = p.size() - 2;
        if (n < f.logged_size || n > f.size) {
          fail(r.offset, "data of '" + it->second.topic + "' holds " + std::to_string(n) + " bytes, its format " +
                             std::to_string(f.logged_size) +
                             (f.logged_size == f.size ? "" : " to " + std::to_string(f.size)));
        }
        m.kind = UlogMessage::Kind::data;
        m.subscription = &it->second;
        m.payload = p.subspan(2);
        const UlogField& ts = *timestamp_field[id];
        const std::uint32_t tsize = size_of(ts.type);
        std::uint64_t raw = 0;
        std::memcpy(&raw, m.payload.data() + ts.offset, tsize);
        Clock& clock = clocks[id];
        if (tsize < 8 && clock.any && raw < clock.last_raw) clock.epoch += std::uint64_t{1} << (8 * tsize);  // a wrap
        clock.last_raw = raw;
        std::uint64_t t = clock.epoch + raw;
        if (ts.type == UlogType::uint8) t *= 1000;  // milliseconds
        if (t > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max()))
          fail(r.offset, "timestamp out of range");
        m.timestamp_us = static_cast<std::int64_t>(t);
        if (clock.any && m.timestamp_us < clock.last) {
          // Out of order within its topic (two publishers, or damage): skipped and counted,
          // as readers downstream rely on time order.
          ++out_of_order;
          skip_message = true;
          return;
        }
        if (log_time && m.timestamp_us - *log_time > max_ulog_time_jump_us) {
          // A day beyond everything before it: no logger is silent that long, a damaged
          // timestamp is. Taken, it would push every later message of its topic out of order.
          ++time_jumps;
          skip_message = true;
          return;
        }
        clock.any = true;
        clock.last = m.timestamp_us;
        log_time = std::max(log_time.value_or(m.timestamp_us), m.timestamp_us);
        return;
      }
      case 'L':
      case 'C': {
        const std::size_t head = r.type == 'L' ? 9 : 11;
        if (p.size() < head) fail(r.offset, "logged string message too short");
        m.kind = UlogMessage::Kind::logged_string;
        m.log_level = p[0];
        if (r.type == 'C') m.tag = load<std::uint16_t>(p.data() + 1);
        const auto t = load<std::uint64_t>(p.data() + head - 8);
        if (t > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max()))
          fail(r.offset, "timestamp out of range");
        m.timestamp_us = static_cast<std::int64_t>(t);
        m.text = {reinterpret_cast<const char*>(p.data()) + head, p.size() - head};
        return;
      }
      case 'S':
        if (p.size() < sync_magic.size() || !std::equal(sync_magic.begin(), sync_magic.end(), p.data())) {
          fail(r.offset, "damaged sync message (bad magic)");
        }
        m.kind = UlogMessage::Kind::sync;
        return;
      case 'O':
        if (p.size() < 2) fail(r.offset, "dropout message too short");
        m.kind = UlogMessage::Kind::dropout;
        m.dropout_ms = load<std::uint16_t>(p.data());
        return;
      default:
        ++unknown;
        m.kind = UlogMessage::Kind::unknown;
        return;
    }
  }

  bool next(UlogMessage& m) {
    for (;;) {
      if (ended) return false;
      const auto raw = next_raw();
      if (!raw) {
        ended = true;
        return false;
      }
      in_data = true;
      skip_message = false;
      handle(*raw, m);
      if (raw->type != 'F' && !skip_message) return true;
    }
  }
};

UlogReader::UlogReader(const std::filesystem::path& path) : state_(std::make_unique<State>()) {
  state_->name = path.string();
  state_->open(path);
}
UlogReader::~UlogReader() = default;
UlogReader::UlogReader(UlogReader&&) noexcept = default;
UlogReader& UlogReader::operator=(UlogReader&&) noexcept = default;

std::uint8_t UlogReader::version() const noexcept { return state_->version; }
std::int64_t UlogReader::start_time_us() const noexcept { return state_->start_time; }
std::int64_t UlogReader::file_size() const noexcept { return state_->size; }
bool UlogReader::has_appended_data() const noexcept { return state_->appended; }
const std::map<std::string, UlogFormat, std::less<>>& UlogReader::formats() const noexcept { return state_->formats; }
const std::vector<UlogValue>& UlogReader::info() const noexcept { return state_->info; }
const std::vector<UlogValue>& UlogReader::multi_info() const noexcept { return state_->multi_info; }
const std::vector<UlogValue>& UlogReader::parameters() const noexcept { return state_->parameters; }
const std::map<std::uint16_t, UlogSubscription>& UlogReader::subscriptions() const noexcept {
  return state_->subscriptions;
}
const UlogValue* UlogReader::find_info(std::string_view n) const noexcept {
  for (const UlogValue& v : state_->info) {
    if (v.name == n) return &v;
  }
  return nullptr;
}
const UlogValue* UlogReader::find_parameter(std::string_view n) const noexcept {
  const auto it = state_->parameter_index.find(n);
  return it == state_->parameter_index.end() ? nullptr : &state_->parameters[it->second];
}
std::int64_t UlogReader::parameters_left_out() const noexcept { return state_->parameters_left_out; }
bool UlogReader::next(UlogMessage& message) { return state_->next(message); }
const std::string& UlogReader::truncation() const noexcept { return state_->truncation; }
std::int64_t UlogReader::unknown_messages() const noexcept { return state_->unknown; }
std::int64_t UlogReader::out_of_order_messages() const noexcept { return state_->out_of_order; }
std::int64_t UlogReader::time_jump_messages() const noexcept { return state_->time_jumps; }

}  // namespace evalt
