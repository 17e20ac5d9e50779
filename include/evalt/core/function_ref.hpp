#pragma once
/// @file
/// A non-owning reference to a callable, for per-slice callbacks: unlike `std::function` it
/// never allocates, so handing a lambda to a stage costs nothing on the hot path.

#include <memory>
#include <type_traits>
#include <utility>

namespace evalt {

template <class Signature>
class FunctionRef;

/// Refers to a callable that must outlive the call it is passed to (pass lambdas directly
/// as arguments; do not store a FunctionRef).
template <class R, class... Args>
class FunctionRef<R(Args...)> {
public:
  // clang-format 14 breaks requires-clauses apart.
  // clang-format off
  template <class F>
    requires(!std::is_same_v<std::remove_cvref_t<F>, FunctionRef> && std::is_invocable_r_v<R, F&, Args...>)
  FunctionRef(F&& f) noexcept  // NOLINT(google-explicit-constructor): implicit by design
      : object_(const_cast<void*>(static_cast<const void*>(std::addressof(f)))),
        call_([](void* object, Args... args) -> R {
          return (*static_cast<std::add_pointer_t<std::remove_reference_t<F>>>(object))(std::forward<Args>(args)...);
        }) {}
  // clang-format on

  R operator()(Args... args) const { return call_(object_, std::forward<Args>(args)...); }

private:
  void* object_;
  R (*call_)(void*, Args...);
};

}  // namespace evalt
