#pragma once
// The readers of binary formats that seek (AEDAT4, ULog) open their files alike.

#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <system_error>

#include "evalt/core/error.hpp"

namespace evalt::io_detail {

/// Opens `path` for reading and finds its size; throws `InputError` naming `name` for a folder,
/// a file that cannot be opened or one that cannot be sought in (a pipe).
inline std::FILE* open_seekable(const std::filesystem::path& path, const std::string& name, std::int64_t& size) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw InputError(name, "is a directory, expected a file");
  std::FILE* file = std::fopen(path.c_str(), "rb");
  if (file == nullptr) throw InputError(name, std::string("cannot open: ") + std::strerror(errno));
  if (std::fseek(file, 0, SEEK_END) != 0 || (size = std::ftell(file)) < 0) {
    std::fclose(file);
    throw InputError(name, "cannot seek in it: give a regular file, not a pipe");
  }
  return file;
}

}  // namespace evalt::io_detail
