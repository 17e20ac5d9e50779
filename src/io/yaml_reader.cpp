#include "evalt/io/yaml_reader.hpp"

#include <algorithm>
#include <system_error>
#include <vector>

#include <opencv2/core.hpp>

#include "evalt/core/error.hpp"

namespace evalt {

YamlReader::YamlReader(const std::filesystem::path& path, std::string_view what) : name_(path.string()) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw InputError(name_, "cannot open: no such file");
  try {
    if (!storage_.open(name_, cv::FileStorage::READ)) throw InputError(name_, "cannot open as YAML");
  } catch (const cv::Exception& e) {
    throw InputError(name_, "not a valid YAML " + std::string(what) + ": " + e.err);
  }
}

cv::FileNode YamlReader::node(std::string_view key) const {
  asked_.emplace(key);
  cv::FileNode n = storage_.root();
  while (!key.empty()) {
    const std::size_t dot = key.find('.');
    const std::string part(key.substr(0, dot));
    if (n.empty() || n.isNone() || !n.isMap()) return {};
    n = n[part];
    key = dot == std::string_view::npos ? std::string_view{} : key.substr(dot + 1);
  }
  return n;
}

bool YamlReader::has(std::string_view key) const {
  const cv::FileNode n = node(key);
  return !n.empty() && !n.isNone();
}

cv::FileNode YamlReader::required(std::string_view key) const {
  if (!has(key)) fail("missing key '" + std::string(key) + "'");
  return node(key);
}

double YamlReader::required_number(std::string_view key) const {
  const cv::FileNode n = required(key);
  if (!n.isInt() && !n.isReal()) fail(key, "must be a number");
  return static_cast<double>(n);
}

int YamlReader::required_integer(std::string_view key) const {
  const cv::FileNode n = required(key);
  if (!n.isInt()) fail(key, "must be an integer");
  return static_cast<int>(n);
}

void YamlReader::read_flag(std::string_view key, bool& value) const {
  if (!has(key)) return;
  const cv::FileNode n = node(key);
  if (!n.isInt()) fail(key, "must be 0 or 1");
  value = static_cast<int>(n) != 0;
}

void YamlReader::read_text(std::string_view key, std::string& value) const {
  if (!has(key)) return;
  const cv::FileNode n = node(key);
  if (!n.isString()) fail(key, "must be a string");
  value = static_cast<std::string>(n);
}

namespace {

/// Edit distance between two keys (insertions, deletions, substitutions).
std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t above = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = above;
    }
  }
  return row[b.size()];
}

}  // namespace

void YamlReader::reject_unknown_keys() const {
  const cv::FileNode root = storage_.root();
  if (root.isMap()) check_keys(root, "");
}

void YamlReader::check_keys(const cv::FileNode& map, const std::string& prefix) const {
  for (auto it = map.begin(); it != map.end(); ++it) {
    const cv::FileNode child = *it;
    const std::string key = prefix + child.name();
    if (asked_.count(key) != 0) continue;  // a value asked for as a whole (a sequence, a matrix)
    const auto inside = asked_.lower_bound(key + ".");
    if (inside != asked_.end() && inside->starts_with(key + ".")) {  // a block of asked keys
      if (!child.isMap()) fail(key, "must be a block of keys");
      check_keys(child, key + ".");
      continue;
    }
    std::string nearest;
    std::size_t best = std::string::npos;
    for (const std::string& known : asked_) {
      // A key cut short or run on ("tilt" for "tilt_deg") is the likeliest slip.
      const bool extends = known.starts_with(key) || key.starts_with(known);
      const std::size_t d = extends ? 0 : edit_distance(key, known);
      if (d < best) {
        best = d;
        nearest = known;
      }
    }
    fail("unknown key '" + key + "'" + (nearest.empty() ? "" : " (did you mean '" + nearest + "'?)"));
  }
}

void YamlReader::fail(std::string_view key, const std::string& what) const {
  throw InputError(name_, "key '" + std::string(key) + "' " + what);
}

void YamlReader::fail(const std::string& message) const { throw InputError(name_, message); }

}  // namespace evalt
