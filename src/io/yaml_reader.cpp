#include "evalt/io/yaml_reader.hpp"

#include <system_error>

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

void YamlReader::fail(std::string_view key, const std::string& what) const {
  throw InputError(name_, "key '" + std::string(key) + "' " + what);
}

void YamlReader::fail(const std::string& message) const { throw InputError(name_, message); }

}  // namespace evalt
