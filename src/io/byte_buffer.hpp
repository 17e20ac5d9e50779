#pragma once
// Bytes that a read or a decompressor overwrites whole, so that growing them writes nothing.

#include <memory>
#include <new>
#include <type_traits>
#include <utility>
#include <vector>

namespace evalt::io_detail {

/// An allocator that turns value-initialisation into default-initialisation: a vector of bytes
/// then grows without zero-filling. On a small file that zero-fill, and the page faults of
/// every page it touches, cost more than decoding the file (the bundled DAVIS346 recording on
/// one VM: 3.4 ms to read with it, 1.0 ms without).
template <class T>
struct UninitialisedAllocator : std::allocator<T> {
  template <class U>
  struct rebind {
    using other = UninitialisedAllocator<U>;
  };
  UninitialisedAllocator() = default;
  template <class U>
  UninitialisedAllocator(const UninitialisedAllocator<U>&) noexcept {}  // NOLINT(google-explicit-constructor)
  template <class U>
  void construct(U* p) noexcept(std::is_nothrow_default_constructible_v<U>) {
    ::new (static_cast<void*>(p)) U;
  }
  template <class U, class... Args>
  void construct(U* p, Args&&... args) {
    ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
  }
};

/// A byte buffer whose `resize` does not write the new bytes.
using ByteBuffer = std::vector<char, UninitialisedAllocator<char>>;

}  // namespace evalt::io_detail
