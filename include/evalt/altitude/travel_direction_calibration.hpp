#pragma once
/// @file
/// The direction of travel in the body frame, learnt from the flow over many slices: the
/// airframe's angle of attack and sideslip, and any error of the camera's mounting, which the
/// nose's direction leaves in every estimate alike.

#include <cstdint>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "evalt/core/travel_direction_estimate.hpp"

namespace evalt {

/// TravelDirectionCalibration's parameters.
struct TravelDirectionCalibrationConfig {
  /// Where it starts: the config's angle of attack (`altitude.angle_of_attack_deg`), degrees,
  /// and no sideslip.
  double angle_of_attack_deg = 0;
  /// How far the airframe's true angle of attack may lie from that start, degrees (1 sigma):
  /// fixed wings cruise at 0-6 degrees.
  double angle_of_attack_sigma_deg = 3;
  /// The same for the sideslip. The flow sees the path over the ground, so a crab in wind is
  /// part of it: 15 degrees in a 4 m/s crosswind at 16 m/s. A turn with little rudder skids by
  /// about the angle of attack times the bank's sine.
  double sideslip_sigma_deg = 10;
  /// How fast the angles may wander, degrees per square root of a second: a random walk, so
  /// that the calibration follows a bank's sideslip and the load factor's angle of attack
  /// within a second or two (0.3: a time constant of about 1 s at 50 slices a second).
  double drift_deg_per_sqrt_s = 0.3;
  /// A slice's direction further than this many sigmas from the calibration is not learnt
  /// from (a moving scene, a flow that LK got wrong).
  double gate_sigma = 3;
  /// After this many rejections in a row the calibration widens back to its start's sigmas: it
  /// had locked onto something wrong, or the airframe's trim changed.
  int max_rejections = 50;
  /// It starts from the median of this many slices' directions (within the start's sigmas),
  /// so that no single slice's bad flow can set it: the bundled 160x120 flight's first usable
  /// slice said -11 degrees of angle of attack.
  int start_slices = 10;
};

/// Learns the body-frame direction of travel as two angles, each a scalar Kalman filter on a
/// random walk: every slice's direction from the flow (with its sigma) is a measurement, gated
/// against the prediction. It starts from the median of its first `start_slices` directions;
/// until then it is the nose, turned by the config's angle of attack.
class TravelDirectionCalibration final {
public:
  using Config = TravelDirectionCalibrationConfig;

  /// Validates the config; throws `ConfigError` with the bad value.
  explicit TravelDirectionCalibration(Config config = {});

  /// Learns from a slice at `t_us` whose flow moves along `direction_body` (unit, body frame,
  /// forwards) with standard error `sigma_deg`. Returns false when the gate refused it.
  bool update(std::int64_t t_us, const Eigen::Vector3d& direction_body, double sigma_deg);

  /// The unit direction of travel in the body frame now.
  Eigen::Vector3d direction_body() const;
  /// The larger of its two sigmas, degrees.
  double sigma_deg() const;
  TravelDirectionEstimate estimate() const;
  /// Whether any slice was learnt from.
  bool learnt() const noexcept { return learnt_; }
  const Config& config() const noexcept { return config_; }

  /// The body-frame angles of a forwards unit direction, degrees: angle of attack, sideslip.
  static Eigen::Vector2d angles_deg(const Eigen::Vector3d& direction_body);

private:
  void restart();

  Config config_;
  std::vector<Eigen::Vector3d> start_;  // the first slices' angles and sigma, until it starts
  Eigen::Vector2d mean_deg_;            // angle of attack, sideslip
  Eigen::Vector2d variance_deg2_;
  std::optional<std::int64_t> last_t_us_;
  int slices_ = 0, rejections_ = 0;
  bool learnt_ = false;
};

}  // namespace evalt
