#pragma once
/// @file
/// How a stage with two independent jobs lets its caller decide whether they run at once.
///
/// Stages stay synchronous and own no threads (threads belong to the pipeline's scheduler,
/// where they can be switched off for deterministic tests); a stage whose work splits into
/// two parts that touch disjoint state takes a `JobRunner` and hands it both.

#include "evalt/core/function_ref.hpp"

namespace evalt {

/// Runs two jobs that share no mutable state, possibly at the same time. Without a runner
/// (a null `JobRunner*`) a stage runs `here`, then `beside`, on the calling thread.
class JobRunner {
public:
  virtual ~JobRunner() = default;
  /// Runs `beside` and `here` and returns when both are done; `here` runs on the calling
  /// thread. On an error, every job that started has finished before the error propagates
  /// (a job that has not started may never run), so neither refers to a dead frame.
  virtual void run_both(FunctionRef<void()> beside, FunctionRef<void()> here) = 0;
};

}  // namespace evalt
