#pragma once
/// @file
/// The direction of travel from the derotated flow itself: with the rotation removed, every
/// flow vector points away from the focus of expansion, so the camera's velocity lies in the
/// plane of each feature's direction and its flow. The velocity the estimator needs is then
/// the speed along that direction, not along the nose: wind crabs the aircraft and the angle
/// of attack tilts its path, and neither is in the thesis' model.

#include <vector>

#include <Eigen/Core>

#include "evalt/geometry/derotation.hpp"

namespace evalt {

/// FocusOfExpansion's parameters.
struct FocusOfExpansionConfig {
  /// Fewest usable vectors for a direction, >= 3.
  int min_vectors = 8;
  /// Reweighting rounds of the robust fit (Tukey's biweight on the plane residuals), 1..50.
  int iterations = 8;
  /// The flow must point away from the focus within this root-mean-square angle, degrees
  /// (0..90; the flow across the planes over the flow's size): the standard error alone
  /// shrinks with the number of vectors even when no single direction fits them. 10: LK's
  /// noise alone makes 4-5 degrees at 7 px of flow over real photographs (3 refused 84 % of
  /// the slices of a 30 s s-turn, 10 refused 14 %, those over grass with few events).
  double max_residual_deg = 10;
};

/// One slice's direction of travel.
struct TravelDirection {
  /// Unit vector in the camera frame, the way the camera moves (towards the focus of expansion).
  Eigen::Vector3d direction_cam = Eigen::Vector3d::UnitZ();
  /// Its standard error, degrees: the larger of the two across the direction, from the spread
  /// of the residuals and how well the features' planes pin the direction down. Errors the
  /// vectors share (a derotation bias) are not in it.
  double sigma_deg = 180;
  int vectors_used = 0;  ///< vectors that kept weight in the fit
  bool valid = false;
};

/// Estimates the direction of travel from derotated flow: each vector i gives the plane normal
/// n_i = d_i x f_i, and the velocity v satisfies n_i . v = 0. The fit minimises each vector's
/// flow across the plane of its bearing and v, (n_i . v) / |d_i x v| (Kanatani's FNS), from
/// the least eigenvector of the unit normals' scatter, both reweighted with Tukey's biweight
/// scaled by the residuals' median absolute deviation. The sign makes the flow point away from
/// v (f_i . v < 0). Exact for noise-free flow of a static scene; a scene that moves (another
/// aircraft) is an outlier.
class FocusOfExpansion final {
public:
  using Config = FocusOfExpansionConfig;

  /// Validates the config; throws `ConfigError` with the bad value.
  explicit FocusOfExpansion(Config config = {});

  TravelDirection estimate(const DerotatedFlow& flow);

private:
  /// Each vector's flow across the plane of its bearing and `u` (the fit's residual).
  void flow_across(const Eigen::Vector3d& u, std::vector<double>& residuals) const;

  Config config_;
  std::vector<Eigen::Vector3d> normals_, units_, bearings_, flows_;  // units_: the unit normals
  std::vector<double> weights_, residuals_, trial_, scratch_;
};

}  // namespace evalt
