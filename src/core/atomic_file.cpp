#include "evalt/core/atomic_file.hpp"

#include <cerrno>
#include <cstring>
#include <string>
#include <system_error>
#include <utility>

#include <unistd.h>

#include "evalt/core/error.hpp"

namespace evalt {

AtomicOutputFile::AtomicOutputFile(std::filesystem::path path) : path_(std::move(path)) {
  temp_path_ = path_;
  temp_path_ += ".partial-" + std::to_string(::getpid());
  file_ = std::fopen(temp_path_.c_str(), "wb");
  if (file_ == nullptr) {
    throw InputError(path_.string(), std::string("cannot create output file: ") + std::strerror(errno));
  }
}

AtomicOutputFile::~AtomicOutputFile() {
  if (file_ != nullptr) {
    std::fclose(file_);
    std::error_code ignored;
    std::filesystem::remove(temp_path_, ignored);
  }
}

void AtomicOutputFile::write(std::string_view bytes) {
  if (file_ == nullptr) throw ConfigError("AtomicOutputFile::write after commit: " + path_.string());
  if (!bytes.empty() && std::fwrite(bytes.data(), 1, bytes.size(), file_) != bytes.size()) {
    throw InputError(path_.string(), std::string("write failed: ") + std::strerror(errno));
  }
}

void AtomicOutputFile::write_at(std::int64_t offset, std::string_view bytes) {
  if (file_ == nullptr) throw ConfigError("AtomicOutputFile::write_at after commit: " + path_.string());
  if (std::fseek(file_, static_cast<long>(offset), SEEK_SET) != 0) {
    throw InputError(path_.string(), std::string("seek failed: ") + std::strerror(errno));
  }
  write(bytes);
  if (std::fseek(file_, 0, SEEK_END) != 0) {
    throw InputError(path_.string(), std::string("seek failed: ") + std::strerror(errno));
  }
}

void AtomicOutputFile::commit() {
  if (file_ == nullptr) throw ConfigError("AtomicOutputFile::commit twice: " + path_.string());
  const bool flushed = std::fflush(file_) == 0;
  const bool closed = std::fclose(file_) == 0;
  file_ = nullptr;
  std::error_code ec;
  if (!flushed || !closed) {
    std::filesystem::remove(temp_path_, ec);
    throw InputError(path_.string(), "write failed while closing the output file");
  }
  std::filesystem::rename(temp_path_, path_, ec);
  if (ec) {
    const std::string reason = ec.message();
    std::filesystem::remove(temp_path_, ec);
    throw InputError(path_.string(), "cannot move output into place: " + reason);
  }
}

void check_output_path(const std::filesystem::path& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw InputError(path.string(), "cannot write: it is a folder");
  const AtomicOutputFile probe(path);  // created and, uncommitted, removed again
}

}  // namespace evalt
