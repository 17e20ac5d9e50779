#pragma once
/// @file
/// Reading the library's YAML files (camera, pipeline config) with OpenCV's FileStorage under
/// one error policy: a missing file, a parse error, a missing or mistyped key is an
/// `InputError` naming the file and the key. Keys are paths: "tracker.window" is `window` in
/// the block `tracker`.

#include <filesystem>
#include <set>
#include <string>
#include <string_view>
#include <type_traits>

#include <opencv2/core/persistence.hpp>

namespace evalt {

class YamlReader final {
public:
  /// Opens and parses `path`; `what` names the kind of file in messages ("camera file").
  YamlReader(const std::filesystem::path& path, std::string_view what);

  /// The node at `key`; an empty node when any part of the path is absent.
  cv::FileNode node(std::string_view key) const;
  /// True when `key` is present with a value.
  bool has(std::string_view key) const;
  /// The node at `key`; "missing key" when absent.
  cv::FileNode required(std::string_view key) const;

  /// The number (integer or real) at `key`; "missing key" when absent.
  double required_number(std::string_view key) const;
  /// The integer at `key`; "missing key" when absent.
  int required_integer(std::string_view key) const;
  /// Sets `value` from the number at `key` when present; keeps it when absent. An integer
  /// field takes an integer only (15.5 for a count is an error, not 15).
  template <class T>
  void read(std::string_view key, T& value) const {
    if (!has(key)) return;
    if constexpr (std::is_integral_v<T>) {
      value = static_cast<T>(required_integer(key));
    } else {
      value = static_cast<T>(required_number(key));
    }
  }
  /// 0 or 1 at `key`, when present.
  void read_flag(std::string_view key, bool& value) const;
  /// A string at `key`, when present.
  void read_text(std::string_view key, std::string& value) const;

  /// Throws `InputError` for the first key of the file that no lookup asked for, naming the
  /// nearest key that was asked for: a misspelt key must not silently keep its default. Call
  /// after reading everything.
  void reject_unknown_keys() const;

  /// Throws `InputError` for the file: "key '<key>' <what>".
  [[noreturn]] void fail(std::string_view key, const std::string& what) const;
  /// Throws `InputError` for the file with `message` as it is.
  [[noreturn]] void fail(const std::string& message) const;
  const std::string& name() const noexcept { return name_; }

private:
  void check_keys(const cv::FileNode& map, const std::string& prefix) const;

  std::string name_;
  cv::FileStorage storage_;
  mutable std::set<std::string, std::less<>> asked_;  // every key looked up, as a path
};

}  // namespace evalt
