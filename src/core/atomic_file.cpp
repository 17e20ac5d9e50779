#include "evalt/core/atomic_file.hpp"

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <random>
#include <string>
#include <system_error>
#include <utility>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include "evalt/core/error.hpp"

namespace evalt {
namespace {

// The temporary files open now, for the interrupt handler: it may only read these slots and
// call unlink and _exit (async-signal-safe), so paths live in fixed buffers.
constexpr int cleanup_slots = 64;
constexpr std::size_t cleanup_path_bytes = 4096;
std::atomic<bool> slot_used[cleanup_slots];
char slot_path[cleanup_slots][cleanup_path_bytes];

int register_partial(const std::filesystem::path& temp) {
  const std::string text = temp.string();
  if (text.size() >= cleanup_path_bytes) return -1;
  for (int i = 0; i < cleanup_slots; ++i) {
    bool expected = false;
    if (slot_used[i].compare_exchange_strong(expected, true)) {
      std::memcpy(slot_path[i], text.c_str(), text.size() + 1);
      std::atomic_signal_fence(std::memory_order_seq_cst);
      return i;
    }
  }
  return -1;  // more open outputs than slots: that one is not cleaned up on a signal
}

void unregister_partial(int& slot) {
  if (slot < 0) return;
  slot_path[slot][0] = '\0';
  slot_used[slot].store(false);
  slot = -1;
}

extern "C" void on_interrupt(int signal) {
  for (int i = 0; i < cleanup_slots; ++i) {
    if (slot_used[i].load() && slot_path[i][0] != '\0') ::unlink(slot_path[i]);
  }
  ::_exit(128 + signal);
}

/// Where a link leads, following every hop; relative hops resolve against their link's folder.
/// A loop (or a chain longer than the kernel follows) is an error naming `path`: replacing the
/// link would destroy what the user set up, and writing through it is impossible.
std::filesystem::path follow_links(const std::filesystem::path& path) {
  constexpr int max_hops = 40;  // Linux's own limit (ELOOP)
  std::filesystem::path p = path;
  std::error_code ec;
  for (int hop = 0; std::filesystem::is_symlink(p, ec); ++hop) {
    if (hop == max_hops) throw InputError(path.string(), "cannot write: a loop of symbolic links");
    std::filesystem::path next = std::filesystem::read_symlink(p, ec);
    if (ec) break;
    p = next.is_absolute() ? next : p.parent_path() / next;
  }
  return p;
}

/// A temporary file beside `target` under a name no one can predict or plant beforehand:
/// created exclusively and never through a link (O_EXCL, O_NOFOLLOW), with the permissions a
/// file created in place would get. Returns the descriptor, or -1 with errno.
int create_temporary(const std::filesystem::path& target, std::filesystem::path& temp) {
  thread_local std::mt19937_64 random_names{std::random_device{}()};
  for (int attempt = 0; attempt < 100; ++attempt) {
    char suffix[24];
    std::snprintf(suffix, sizeof suffix, "%016llx", static_cast<unsigned long long>(random_names()));
    temp = target;
    temp += std::string(".partial-") + suffix;
    const int fd = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0666);
    if (fd >= 0 || errno != EEXIST) return fd;
  }
  return -1;
}

/// Opens a FIFO for writing once a reader has opened it, waiting at most `wait_ms`: a plain
/// open would block without a word until one comes.
int open_fifo_for_writing(const std::filesystem::path& path, const std::filesystem::path& fifo) {
  constexpr int wait_ms = 10'000, poll_ms = 50;
  for (int waited = 0;; waited += poll_ms) {
    const int fd = ::open(fifo.c_str(), O_WRONLY | O_NONBLOCK | O_CLOEXEC);
    if (fd >= 0) {
      ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) & ~O_NONBLOCK);  // writes then wait for the reader
      return fd;
    }
    if (errno != ENXIO) return -1;  // ENXIO: no reader yet
    if (waited >= wait_ms) {
      throw InputError(path.string(), "cannot write: no reader opened this FIFO within " +
                                          std::to_string(wait_ms / 1000) + " s (start the reader first)");
    }
    ::usleep(poll_ms * 1000);
  }
}

/// What an output path is: a new or regular file (replaced), an existing FIFO, or another
/// stream (a device, a socket), both written in place. A folder in the way is an error naming
/// `path`.
enum class OutputKind { file, fifo, stream };
OutputKind kind_of_output(const std::filesystem::path& path, const std::filesystem::path& target) {
  struct stat st {};
  if (::stat(target.c_str(), &st) != 0) return OutputKind::file;  // a new file
  if (S_ISDIR(st.st_mode)) throw InputError(path.string(), "cannot write: it is a folder");
  if (S_ISFIFO(st.st_mode)) return OutputKind::fifo;
  return S_ISREG(st.st_mode) ? OutputKind::file : OutputKind::stream;
}

/// The same file, whatever the spelling and the links on the way: by device and inode when
/// both exist, else by the lexically normal absolute paths their links lead to.
bool same_file(const std::filesystem::path& a, const std::filesystem::path& b) {
  std::error_code ec;
  if (std::filesystem::equivalent(a, b, ec)) return true;
  const auto normal = [](const std::filesystem::path& p) {
    std::error_code ignored;
    return std::filesystem::absolute(follow_links(p), ignored).lexically_normal();
  };
  return normal(a) == normal(b);
}

}  // namespace

AtomicOutputFile::AtomicOutputFile(std::filesystem::path path) : path_(std::move(path)) {
  target_ = follow_links(path_);
  const OutputKind kind = kind_of_output(path_, target_);
  in_place_ = kind != OutputKind::file;  // a device, FIFO or socket is written, not replaced
  int fd = -1;
  if (kind == OutputKind::fifo) {
    fd = open_fifo_for_writing(path_, target_);
  } else if (in_place_) {
    fd = ::open(target_.c_str(), O_WRONLY | O_TRUNC | O_CLOEXEC);
  } else {
    // In the target's own folder, so that the rename stays on its file system.
    std::filesystem::path temp;
    fd = create_temporary(target_, temp);
    if (fd >= 0) {
      temp_path_ = std::move(temp);
      cleanup_slot_ = register_partial(temp_path_);
    }
  }
  if (fd >= 0) file_ = ::fdopen(fd, "wb");
  if (file_ == nullptr) {
    const int error = errno;
    if (fd >= 0) ::close(fd);
    if (!temp_path_.empty()) ::unlink(temp_path_.c_str());
    unregister_partial(cleanup_slot_);
    // The temporary file is what failed: say where, or a file that exists (in /proc, say)
    // reads as "No such file or directory".
    const std::string folder = target_.parent_path().empty() ? "." : target_.parent_path().string();
    const std::string where = in_place_ ? "" : "a new file in " + folder + ": ";
    throw InputError(path_.string(), "cannot create output file: " + where + std::strerror(error));
  }
}

AtomicOutputFile::~AtomicOutputFile() {
  if (file_ != nullptr) {
    std::fclose(file_);
    if (!in_place_) {
      std::error_code ignored;
      std::filesystem::remove(temp_path_, ignored);
    }
  }
  unregister_partial(cleanup_slot_);
}

void AtomicOutputFile::write(std::string_view bytes) {
  if (file_ == nullptr) throw ConfigError("AtomicOutputFile::write after commit: " + path_.string());
  if (!bytes.empty() && std::fwrite(bytes.data(), 1, bytes.size(), file_) != bytes.size()) {
    throw InputError(path_.string(), std::string("write failed: ") + std::strerror(errno));
  }
}

void AtomicOutputFile::write_at(std::int64_t offset, std::string_view bytes) {
  if (file_ == nullptr) throw ConfigError("AtomicOutputFile::write_at after commit: " + path_.string());
  if (in_place_) throw InputError(path_.string(), "cannot go back in a stream output: write a regular file");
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
  const int flush_errno = errno;
  const bool closed = std::fclose(file_) == 0;
  file_ = nullptr;
  std::error_code ec;
  if (!flushed || !closed) {
    if (!in_place_) std::filesystem::remove(temp_path_, ec);
    unregister_partial(cleanup_slot_);
    throw InputError(path_.string(), std::string("write failed: ") + std::strerror(flushed ? errno : flush_errno));
  }
  if (in_place_) return;
  std::filesystem::rename(temp_path_, target_, ec);
  if (ec) {
    const std::string reason = ec.message();
    std::filesystem::remove(temp_path_, ec);
    unregister_partial(cleanup_slot_);
    throw InputError(path_.string(), "cannot move output into place: " + reason);
  }
  unregister_partial(cleanup_slot_);
}

void check_output_path(const std::filesystem::path& path) {
  // A device or FIFO is checked by opening it when the run writes it: opening a FIFO now would
  // block until a reader comes, and writing nothing to a device could already do something.
  if (kind_of_output(path, follow_links(path)) != OutputKind::file) return;
  const AtomicOutputFile probe(path);  // created and, uncommitted, removed again
}

void check_outputs(std::span<const std::filesystem::path> outputs, std::span<const std::filesystem::path> inputs) {
  for (std::size_t i = 0; i < outputs.size(); ++i) {
    if (outputs[i].empty()) continue;
    for (std::size_t j = 0; j < i; ++j) {
      if (!outputs[j].empty() && same_file(outputs[i], outputs[j])) {
        throw InputError(outputs[i].string(), "given as two outputs: each output needs a path of its own");
      }
    }
    for (const std::filesystem::path& input : inputs) {
      if (!input.empty() && same_file(outputs[i], input)) {
        throw InputError(outputs[i].string(), "is an input of this run: writing it would replace what is read");
      }
    }
    check_output_path(outputs[i]);
  }
}

void remove_partial_outputs_on_interrupt() {
  struct sigaction action {};
  action.sa_handler = on_interrupt;
  sigemptyset(&action.sa_mask);
  for (const int signal : {SIGINT, SIGTERM}) {
    struct sigaction previous {};
    sigaction(signal, nullptr, &previous);
    // An ignored signal stays ignored: a shell starts background jobs ignoring SIGINT, so that
    // Ctrl-C at the terminal is not theirs.
    if (previous.sa_handler != SIG_IGN) sigaction(signal, &action, nullptr);
  }
}

}  // namespace evalt
