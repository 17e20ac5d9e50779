#pragma once
/// @file
/// The direction of travel calibrated from the flow, as a slice's result and the report give it
/// (`TravelDirectionCalibration` makes it).

namespace evalt {

/// The calibrated direction of travel in the body frame: the angles between it and the nose.
struct TravelDirectionEstimate {
  double angle_of_attack_deg = 0;  ///< nose above the path through the air: positive
  double sideslip_deg = 0;         ///< the air from the right: positive
  /// Standard deviations, degrees: of the angles the slices share, not of one slice's.
  double angle_of_attack_sigma_deg = 0, sideslip_sigma_deg = 0;
  int slices = 0;  ///< slices learnt from
};

}  // namespace evalt
