#pragma once
// Opening an OpenCV FileStorage YAML file with the library's error policy: a missing file or
// a parse error is an InputError naming the file.

#include <filesystem>
#include <string>
#include <system_error>

#include <opencv2/core/persistence.hpp>

#include "evalt/core/error.hpp"

namespace evalt::io_detail {

/// `what` names the kind of file in the message ("camera file", "config").
inline cv::FileStorage open_yaml(const std::filesystem::path& path, const char* what) {
  const std::string name = path.string();
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw InputError(name, "cannot open: no such file");
  cv::FileStorage fs;
  try {
    if (!fs.open(name, cv::FileStorage::READ)) throw InputError(name, "cannot open as YAML");
  } catch (const cv::Exception& e) {
    throw InputError(name, std::string("not a valid YAML ") + what + ": " + e.err);
  }
  return fs;
}

}  // namespace evalt::io_detail
