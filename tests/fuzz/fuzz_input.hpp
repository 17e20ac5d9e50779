#pragma once
// The readers take paths, as users give them: each fuzz input becomes a file (on tmpfs where
// there is one) whose extension the reader under test expects.

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <system_error>
#include <vector>

#include <unistd.h>

#include "evalt/core/error.hpp"
#include "evalt/core/event.hpp"

namespace evalt::fuzz {

/// What a reader's `read(batch)` hands out until its end or an `InputError`: every batch, then
/// the error's message. Decoding on io threads must change neither.
struct Reading {
  std::vector<EventBuffer> batches;
  std::string error;
  bool operator==(const Reading&) const = default;
};

template <class Read>
Reading read_through(Read&& read) {
  Reading r;
  EventBuffer batch;
  try {
    while (read(batch)) r.batches.push_back(batch);
  } catch (const InputError& e) {
    r.error = e.what();
  }
  return r;
}

/// A folder of this process's own, removed at exit.
struct InputFolder {
  std::filesystem::path path;
  InputFolder() {
    std::error_code ec;
    const std::filesystem::path base = std::filesystem::is_directory("/dev/shm", ec)
                                           ? std::filesystem::path("/dev/shm")
                                           : std::filesystem::temp_directory_path();
    path = base / ("evalt-fuzz-" + std::to_string(::getpid()));
    std::filesystem::create_directories(path);
  }
  ~InputFolder() {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
};

/// The file of this process that holds the current input; `extension` as ".aedat4".
inline std::filesystem::path input_path(const char* extension) {
  static const InputFolder folder;
  return folder.path / (std::string("input") + extension);
}

/// Writes `data` to `input_path(extension)` and returns that path.
inline std::filesystem::path write_input(const std::uint8_t* data, std::size_t size, const char* extension) {
  const auto path = input_path(extension);
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  out.close();
  if (!out) std::abort();  // the harness itself failed: not a finding of the reader
  return path;
}

/// Aborts (a finding) when `samples` are not in time order, which the readers promise.
template <class Samples>
void check_ordered(const Samples& samples) {
  if (!std::is_sorted(samples.begin(), samples.end(), [](const auto& a, const auto& b) { return a.t < b.t; }))
    std::abort();
}

}  // namespace evalt::fuzz
