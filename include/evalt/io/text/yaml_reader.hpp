#pragma once
/// @file
/// Reading the library's YAML files (camera, pipeline config) under one error policy: a
/// missing file, a parse error, a missing, mistyped, duplicated or unknown key is an
/// `InputError` naming the file and, where the file has it, the line and column. Keys are
/// paths: "tracker.window" is `window` in the block `tracker`.
///
/// The files are YAML 1.2 as yaml-cpp reads it, and OpenCV FileStorage's dialect of it stays
/// readable: the `%YAML:1.0` first line, and `!!opencv-matrix` maps (`rows, cols, dt, data`).

#include <cstddef>
#include <filesystem>
#include <iosfwd>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace evalt {

class YamlReader final {
public:
  /// Opens and parses `path`; `what` names the kind of file in messages ("camera file").
  YamlReader(const std::filesystem::path& path, std::string_view what);
  /// Parses `text`, a file's part held elsewhere (a study's variant); `name` stands for the
  /// file in messages.
  static YamlReader from_text(std::string_view text, std::string name, std::string_view what);
  ~YamlReader();
  YamlReader(YamlReader&&) noexcept;
  YamlReader& operator=(YamlReader&&) noexcept;

  /// True when `key` is present with a value (not `~` or empty).
  bool has(std::string_view key) const;

  /// The finite number (integer or real, a plain scalar) at `key`; "missing key" when absent.
  double required_number(std::string_view key) const;
  /// The integer at `key`; "missing key" when absent. 15.5 is not an integer.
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
  /// The sequence of exactly `count` finite numbers at `key`, when present; `meaning` says what they
  /// are in the message ("k1 k2 p1 p2 k3").
  std::optional<std::vector<double>> read_numbers(std::string_view key, std::size_t count,
                                                  std::string_view meaning) const;
  /// The `rows` x `cols` matrix at `key`, row-major, when present: an OpenCV matrix
  /// (`!!opencv-matrix` with `rows`, `cols`, `dt`, `data`) or a sequence of rows.
  std::optional<std::vector<double>> read_matrix(std::string_view key, int rows, int cols) const;

  /// Throws `InputError` for the first key of the file that no lookup asked for, naming the
  /// nearest key that was asked for: a misspelt key must not silently keep its default. Call
  /// after reading everything.
  void reject_unknown_keys() const;

  /// Throws `InputError` at the value of `key` (its line and column): "key '<key>' <what>".
  [[noreturn]] void fail(std::string_view key, const std::string& what) const;
  /// Throws `InputError` at the value of `key` (its line and column) with `message` as it is;
  /// for the file when the key is absent.
  [[noreturn]] void fail_at(std::string_view key, const std::string& message) const;
  /// Throws `InputError` for the file with `message` as it is.
  [[noreturn]] void fail(const std::string& message) const;
  const std::string& name() const noexcept;

private:
  YamlReader();
  void parse(std::istream& in, std::string_view what);
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace evalt
