#pragma once
/// @file
/// How a stage with two independent jobs lets its caller decide whether they run at once.
///
/// Stages stay synchronous and own no threads (threads belong to the pipeline's scheduler,
/// where they can be switched off for deterministic tests); a stage whose work splits into
/// two parts that touch disjoint state takes a `JobRunner` and hands it both.

#include "evalt/core/function_ref.hpp"

namespace evalt {

/// Runs two jobs that share no mutable state, possibly at the same time.
class JobRunner {
public:
  virtual ~JobRunner() = default;
  /// Runs `beside` and `here` and returns when both are done. `here` runs on the calling
  /// thread. If either throws, both have finished before the first error is rethrown.
  virtual void run_both(FunctionRef<void()> beside, FunctionRef<void()> here) = 0;
};

/// The sequential schedule: `here`, then `beside`, on the calling thread.
class SequentialJobRunner final : public JobRunner {
public:
  void run_both(FunctionRef<void()> beside, FunctionRef<void()> here) override {
    here();
    beside();
  }
};

}  // namespace evalt
