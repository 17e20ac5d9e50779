#include "evalt/io/text/yaml_reader.hpp"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>
#include <system_error>
#include <unordered_map>
#include <utility>

#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/exceptions.h>
#include <yaml-cpp/parser.h>

#include "evalt/core/error.hpp"

namespace evalt {
namespace {

constexpr std::uintmax_t max_file_bytes = 1u << 20;  // a config or camera file is a few KiB
constexpr std::size_t max_suggested_key = 64;        // longer unknown keys get no "did you mean"
constexpr std::size_t max_shown_key = 200;           // an error line quotes at most this much of a key
constexpr std::size_t max_depth = 64;

/// A YAML node as the readers need it: yaml-cpp parses, and this tree keeps every node's
/// position and whether a scalar was written plain (only a plain scalar can be a number).
struct Node {
  enum class Kind { null, scalar, sequence, map };
  Kind kind = Kind::null;
  std::string text;                   // a scalar's value
  bool plain = false;                 // unquoted and untagged
  std::int64_t line = 0, column = 0;  // 1-based
  std::vector<Node> items;            // a sequence's items, or a map's values
  std::vector<std::string> keys;      // a map's keys, beside their values
  std::vector<std::pair<std::int64_t, std::int64_t>> key_positions;

  const Node* find(std::string_view key) const {
    for (std::size_t i = 0; i < keys.size(); ++i) {
      if (keys[i] == key) return &items[i];
    }
    return nullptr;
  }
};

std::int64_t one_based(int mark) { return mark < 0 ? 1 : static_cast<std::int64_t>(mark) + 1; }

/// Builds the tree from yaml-cpp's parse events, refusing what our files never need and a
/// hostile file could abuse: aliases, keys that are not plain text, duplicate keys, deep nesting,
/// more than one document.
class TreeBuilder final : public YAML::EventHandler {
public:
  TreeBuilder(const std::string& name, Node& root) : name_(name), root_(root) {}

  void OnDocumentStart(const YAML::Mark& m) override {
    if (++documents_ > 1) fail(m, "holds more than one YAML document");
  }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark& m, YAML::anchor_t) override { add(make(Node::Kind::null, m)); }
  void OnAlias(const YAML::Mark& m, YAML::anchor_t) override { fail(m, "aliases (*name) are not supported"); }
  void OnScalar(const YAML::Mark& m, const std::string& tag, YAML::anchor_t, const std::string& value) override {
    Node n = make(Node::Kind::scalar, m);
    n.text = value;
    n.plain = tag == "?";
    add(std::move(n));
  }
  void OnSequenceStart(const YAML::Mark& m, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {
    open(make(Node::Kind::sequence, m));
  }
  void OnSequenceEnd() override { close(); }
  void OnMapStart(const YAML::Mark& m, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {
    open(make(Node::Kind::map, m));
  }
  void OnMapEnd() override { close(); }

private:
  struct Open {
    Node node;
    bool has_key = false;                                 // a map's key read, its value not yet
    std::unordered_map<std::string, std::int64_t> lines;  // a map's keys so far, and their lines
  };

  [[noreturn]] void fail(const YAML::Mark& m, const std::string& message) const {
    throw InputError(name_, one_based(m.line), one_based(m.column), message);
  }

  static Node make(Node::Kind kind, const YAML::Mark& m) {
    Node n;
    n.kind = kind;
    n.line = one_based(m.line);
    n.column = one_based(m.column);
    return n;
  }

  void open(Node n) {
    if (!open_.empty() && open_.back().node.kind == Node::Kind::map && !open_.back().has_key) {
      throw InputError(name_, n.line, n.column, "a key must be plain text, not a block or a list");
    }
    if (open_.size() >= max_depth) {
      throw InputError(name_, n.line, n.column, "nested deeper than " + std::to_string(max_depth) + " levels");
    }
    open_.push_back({std::move(n), false, {}});
  }

  void close() {
    Node n = std::move(open_.back().node);
    open_.pop_back();
    add(std::move(n));
  }

  void add(Node n) {
    if (open_.empty()) {
      root_ = std::move(n);
      return;
    }
    Open& parent = open_.back();
    Node& p = parent.node;
    if (p.kind == Node::Kind::sequence) {
      p.items.push_back(std::move(n));
      return;
    }
    if (parent.has_key) {
      p.items.push_back(std::move(n));
      parent.has_key = false;
      return;
    }
    if (n.kind != Node::Kind::scalar) throw InputError(name_, n.line, n.column, "a key must be plain text");
    // Keys are looked up as dotted paths: "tracker.window" as one key would match and be ignored.
    if (n.text.find('.') != std::string::npos) {
      throw InputError(name_, n.line, n.column, "key '" + n.text + "' must not contain '.': nest it as a block");
    }
    if (const auto [first, added] = parent.lines.emplace(n.text, n.line); !added) {
      throw InputError(name_, n.line, n.column,
                       "duplicate key '" + n.text + "' (first at line " + std::to_string(first->second) + ")");
    }
    p.keys.push_back(std::move(n.text));
    p.key_positions.emplace_back(n.line, n.column);
    parent.has_key = true;
  }

  const std::string& name_;
  Node& root_;
  std::vector<Open> open_;
  int documents_ = 0;
};

bool is_null(const Node* n) { return n == nullptr || n->kind == Node::Kind::null; }

/// YAML 1.2's infinities and NaN, in the spellings YAML and OpenCV write.
std::optional<double> special_real(std::string_view s) {
  std::string lower(s);
  std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char c) { return std::tolower(c); });
  if (lower == ".inf" || lower == "+.inf") return std::numeric_limits<double>::infinity();
  if (lower == "-.inf") return -std::numeric_limits<double>::infinity();
  if (lower == ".nan") return std::numeric_limits<double>::quiet_NaN();
  return std::nullopt;
}

std::optional<double> as_number(const Node& n) {
  if (n.kind != Node::Kind::scalar || !n.plain || n.text.empty()) return std::nullopt;
  if (const auto special = special_real(n.text)) return special;
  std::string_view s = n.text;
  if (s.front() == '+') s.remove_prefix(1);
  if (n.text.front() == '+' && (s.empty() || s.front() == '+' || s.front() == '-')) return std::nullopt;  // "+-3"
  double v = 0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc{} || end != s.data() + s.size()) return std::nullopt;
  return v;
}

std::optional<long long> as_integer(const Node& n) {
  if (n.kind != Node::Kind::scalar || !n.plain || n.text.empty()) return std::nullopt;
  std::string_view s = n.text;
  if (s.front() == '+') s.remove_prefix(1);
  if (n.text.front() == '+' && (s.empty() || s.front() == '+' || s.front() == '-')) return std::nullopt;
  long long v = 0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc{} || end != s.data() + s.size()) return std::nullopt;
  return v;
}

/// Edit distance between two keys (insertions, deletions, substitutions).
std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t above = row[j];
      row[j] = std::min(std::min(row[j], row[j - 1]) + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1));
      diagonal = above;
    }
  }
  return row[b.size()];
}

}  // namespace

struct YamlReader::State {
  std::string name;
  Node root;
  mutable std::set<std::string, std::less<>> asked;  // every key looked up, as a path

  const Node* find(std::string_view key) const {
    asked.emplace(key);
    const Node* n = &root;
    while (!key.empty()) {
      if (n->kind != Node::Kind::map) return nullptr;
      const std::size_t dot = key.find('.');
      n = n->find(key.substr(0, dot));
      if (n == nullptr) return nullptr;
      key = dot == std::string_view::npos ? std::string_view{} : key.substr(dot + 1);
    }
    return n;
  }

  [[noreturn]] void fail_at(const Node& n, const std::string& message) const {
    throw InputError(name, n.line, n.column, message);
  }

  const Node& required(std::string_view key) const {
    const Node* n = find(key);
    if (is_null(n)) throw InputError(name, "missing key '" + std::string(key) + "'");
    return *n;
  }

  /// What an unknown key may be a slip of: every key asked for, and every block at the
  /// unknown key's depth that holds one ("slicerr" is nearest to the block "slicer", not to a
  /// key of another block).
  std::set<std::string, std::less<>> candidates(std::string_view unknown) const {
    const auto depth = std::count(unknown.begin(), unknown.end(), '.');
    std::set<std::string, std::less<>> out;
    for (const std::string& key : asked) {
      out.insert(key);
      std::size_t dot = key.find('.');
      for (long i = 0; i < depth && dot != std::string::npos; ++i) dot = key.find('.', dot + 1);
      if (dot != std::string::npos) out.insert(key.substr(0, dot));
    }
    return out;
  }

  void check_keys(const Node& map, const std::string& prefix) const {
    for (std::size_t i = 0; i < map.keys.size(); ++i) {
      const std::string key = prefix + map.keys[i];
      const Node& child = map.items[i];
      if (asked.count(key) != 0) continue;  // a value asked for as a whole (a sequence, a matrix)
      const auto inside = asked.lower_bound(key + ".");
      if (inside != asked.end() && inside->starts_with(key + ".")) {  // a block of asked keys
        if (child.kind != Node::Kind::map) fail_at(child, "key '" + key + "' must be a block of keys");
        check_keys(child, key + ".");
        continue;
      }
      std::string nearest;
      // No slip makes a key this long out of one we know, and its distance to every known key
      // would cost a damaged file seconds.
      if (key.size() <= max_suggested_key) {
        std::size_t best = std::string::npos;
        for (const std::string& known : candidates(key)) {
          // A key cut short or run on ("tilt" for "tilt_deg") is the likeliest slip.
          const bool extends = known.starts_with(key) || key.starts_with(known);
          const std::size_t length_gap =
              key.size() > known.size() ? key.size() - known.size() : known.size() - key.size();
          if (!extends && length_gap >= best) continue;  // the gap is a lower bound of the distance
          const std::size_t d = extends ? 0 : edit_distance(key, known);
          if (d < best) {
            best = d;
            nearest = known;
          }
        }
      }
      const std::string shown = key.size() <= max_shown_key ? key : key.substr(0, max_shown_key) + "...";
      const auto [line, column] = map.key_positions[i];
      throw InputError(name, line, column,
                       "unknown key '" + shown + "'" + (nearest.empty() ? "" : " (did you mean '" + nearest + "'?)"));
    }
  }
};

YamlReader::YamlReader(const std::filesystem::path& path, std::string_view what) : state_(std::make_unique<State>()) {
  state_->name = path.string();
  const std::string& name = state_->name;
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw InputError(name, "cannot open: no such file");
  const std::uintmax_t size = std::filesystem::file_size(path, ec);
  if (!ec && size > max_file_bytes) {
    throw InputError(name, "too large for a " + std::string(what) + " (" + std::to_string(size) + " bytes; at most " +
                               std::to_string(max_file_bytes) + ")");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(name, std::string("cannot open: ") + std::strerror(errno));
  parse(in, what);
}

YamlReader::YamlReader() : state_(std::make_unique<State>()) {}

YamlReader YamlReader::from_text(std::string_view text, std::string name, std::string_view what) {
  YamlReader reader;
  reader.state_->name = std::move(name);
  if (text.size() > max_file_bytes) throw InputError(reader.state_->name, "too large for a " + std::string(what));
  std::istringstream in{std::string(text)};
  reader.parse(in, what);
  return reader;
}

void YamlReader::parse(std::istream& in, std::string_view what) {
  const std::string& name = state_->name;
  try {
    YAML::Parser parser(in);
    TreeBuilder builder(name, state_->root);
    while (parser.HandleNextDocument(builder)) {}
  } catch (const YAML::Exception& e) {
    const std::string message = "not a valid YAML " + std::string(what) + ": " + e.msg;
    if (e.mark.is_null()) throw InputError(name, message);
    throw InputError(name, one_based(e.mark.line), one_based(e.mark.column), message);
  }
  const Node& root = state_->root;
  if (root.kind != Node::Kind::map && root.kind != Node::Kind::null) {
    state_->fail_at(root, "a " + std::string(what) + " must be a block of keys (key: value lines)");
  }
}

YamlReader::~YamlReader() = default;
YamlReader::YamlReader(YamlReader&&) noexcept = default;
YamlReader& YamlReader::operator=(YamlReader&&) noexcept = default;

const std::string& YamlReader::name() const noexcept { return state_->name; }

bool YamlReader::has(std::string_view key) const { return !is_null(state_->find(key)); }

double YamlReader::required_number(std::string_view key) const {
  const auto v = as_number(state_->required(key));
  if (!v) fail(key, "must be a number");
  // No parameter means "unbounded" by infinity, and NaN passes every range check.
  if (!std::isfinite(*v)) fail(key, "must be a finite number");
  return *v;
}

int YamlReader::required_integer(std::string_view key) const {
  const auto v = as_integer(state_->required(key));
  if (!v) fail(key, "must be an integer");
  if (*v < std::numeric_limits<int>::min() || *v > std::numeric_limits<int>::max()) {
    fail(key, "is out of range for an integer");
  }
  return static_cast<int>(*v);
}

void YamlReader::read_flag(std::string_view key, bool& value) const {
  if (!has(key)) return;
  const auto v = as_integer(state_->required(key));
  if (!v || (*v != 0 && *v != 1)) fail(key, "must be 0 or 1");
  value = *v == 1;
}

void YamlReader::read_text(std::string_view key, std::string& value) const {
  if (!has(key)) return;
  const Node& n = state_->required(key);
  if (n.kind != Node::Kind::scalar) fail(key, "must be a string");
  value = n.text;
}

std::optional<std::vector<double>> YamlReader::read_numbers(std::string_view key, std::size_t count,
                                                            std::string_view meaning) const {
  if (!has(key)) return std::nullopt;
  const Node& n = state_->required(key);
  const std::string expected =
      "must be a sequence of " + std::to_string(count) + " numbers (" + std::string(meaning) + ")";
  if (n.kind != Node::Kind::sequence || n.items.size() != count) fail(key, expected);
  std::vector<double> out;
  for (const Node& item : n.items) {
    const auto v = as_number(item);
    if (!v || !std::isfinite(*v)) state_->fail_at(item, "key '" + std::string(key) + "' " + expected);
    out.push_back(*v);
  }
  return out;
}

std::optional<std::vector<double>> YamlReader::read_matrix(std::string_view key, int rows, int cols) const {
  if (!has(key)) return std::nullopt;
  const Node& n = state_->required(key);
  const std::string shape = std::to_string(rows) + "x" + std::to_string(cols);
  const auto count = static_cast<std::size_t>(rows) * static_cast<std::size_t>(cols);
  std::vector<const Node*> values;
  if (n.kind == Node::Kind::map) {  // OpenCV's matrix
    const Node *r = n.find("rows"), *c = n.find("cols"), *data = n.find("data");
    if (r == nullptr || c == nullptr || data == nullptr || as_integer(*r) != rows || as_integer(*c) != cols) {
      fail(key, "must be a " + shape + " matrix (rows: " + std::to_string(rows) + ", cols: " + std::to_string(cols) +
                    ", data: [...])");
    }
    if (data->kind != Node::Kind::sequence)
      state_->fail_at(*data, "key '" + std::string(key) + "' data must be a list");
    for (const Node& v : data->items) values.push_back(&v);
  } else if (n.kind == Node::Kind::sequence) {  // [[a, b, c], ...] or [a, b, c, ...]
    for (const Node& row : n.items) {
      if (row.kind == Node::Kind::sequence) {
        if (row.items.size() != static_cast<std::size_t>(cols)) {
          state_->fail_at(row, "key '" + std::string(key) + "' must be a " + shape + " matrix");
        }
        for (const Node& v : row.items) values.push_back(&v);
      } else {
        values.push_back(&row);
      }
    }
  }
  if (values.size() != count) fail(key, "must be a " + shape + " matrix");
  std::vector<double> out;
  for (const Node* v : values) {
    const auto x = as_number(*v);
    if (!x || !std::isfinite(*x)) state_->fail_at(*v, "key '" + std::string(key) + "' must hold finite numbers");
    out.push_back(*x);
  }
  return out;
}

void YamlReader::reject_unknown_keys() const {
  if (state_->root.kind == Node::Kind::map) state_->check_keys(state_->root, "");
}

void YamlReader::fail(std::string_view key, const std::string& what) const {
  const std::string message = "key '" + std::string(key) + "' " + what;
  const Node* n = state_->find(key);
  if (n == nullptr) throw InputError(state_->name, message);
  state_->fail_at(*n, message);
}

void YamlReader::fail_at(std::string_view key, const std::string& message) const {
  const Node* n = state_->find(key);
  if (n == nullptr) throw InputError(state_->name, message);
  state_->fail_at(*n, message);
}

void YamlReader::fail(const std::string& message) const { throw InputError(state_->name, message); }

}  // namespace evalt
