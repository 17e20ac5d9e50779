#pragma once
/// @file
/// Two-stage outlier rejection of flow vectors (thesis section 4.3.4).

#include <cstdint>
#include <vector>

#include "evalt/flow/flow_field.hpp"

namespace evalt {

/// FlowFilter's parameters. Defaults are the thesis' values.
struct FlowFilterConfig {
  /// Stage 1: vectors longer than this are dropped, pixels, > 0 (thesis: 60).
  float max_magnitude_px = 60.0f;
  /// Stage 2: magnitudes outside [Q1 - k IQR, Q3 + k IQR] are dropped; k >= 0 (thesis: 1.5).
  float iqr_factor = 1.5f;
  /// Below this many survivors of stage 1 the quartiles mean little and stage 2 is skipped,
  /// >= 4 (four points are the fewest that have distinct quartiles).
  int min_vectors_for_iqr = 4;
};

/// Keeps the tracked vectors that pass a magnitude cap and then Tukey's fences on the
/// magnitudes. Quartiles interpolate linearly between order statistics (the common "type 7"
/// definition, numpy's default). The survivors are reported as indices into the field, in
/// increasing order, so callers can trace every kept vector to its feature.
class FlowFilter final {
public:
  using Config = FlowFilterConfig;

  /// Validates the config; throws `ConfigError` with the bad value.
  explicit FlowFilter(Config config = {});

  /// Replaces `kept` with the indices of `flow.vectors` that pass. Untracked vectors never pass.
  void select(const FlowField& flow, std::vector<std::uint32_t>& kept);

  const Config& config() const noexcept { return config_; }

private:
  Config config_;
  std::vector<float> magnitudes_;
  std::vector<float> sorted_;
};

}  // namespace evalt
