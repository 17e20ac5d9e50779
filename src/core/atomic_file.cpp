#include "evalt/core/atomic_file.hpp"

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstring>
#include <string>
#include <system_error>
#include <utility>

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
std::filesystem::path follow_links(std::filesystem::path p) {
  std::error_code ec;
  for (int hop = 0; hop < 40 && std::filesystem::is_symlink(p, ec); ++hop) {
    std::filesystem::path next = std::filesystem::read_symlink(p, ec);
    if (ec) break;
    p = next.is_absolute() ? next : p.parent_path() / next;
  }
  return p;
}

/// How an output path is written: whether it is an existing stream (device, FIFO, socket),
/// written in place. A folder in the way is an error naming `path`.
bool is_stream_output(const std::filesystem::path& path, const std::filesystem::path& target) {
  struct stat st {};
  if (::stat(target.c_str(), &st) != 0) return false;  // a new file
  if (S_ISDIR(st.st_mode)) throw InputError(path.string(), "cannot write: it is a folder");
  return !S_ISREG(st.st_mode);
}

}  // namespace

AtomicOutputFile::AtomicOutputFile(std::filesystem::path path) : path_(std::move(path)) {
  target_ = follow_links(path_);
  in_place_ = is_stream_output(path_, target_);  // a device, FIFO or socket is written, not replaced
  if (in_place_) {
    file_ = std::fopen(target_.c_str(), "wb");
  } else {
    temp_path_ = target_;
    temp_path_ += ".partial-" + std::to_string(::getpid());
    file_ = std::fopen(temp_path_.c_str(), "wb");
    if (file_ != nullptr) cleanup_slot_ = register_partial(temp_path_);
  }
  if (file_ == nullptr) {
    throw InputError(path_.string(), std::string("cannot create output file: ") + std::strerror(errno));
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
  if (is_stream_output(path, follow_links(path))) return;
  const AtomicOutputFile probe(path);  // created and, uncommitted, removed again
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
