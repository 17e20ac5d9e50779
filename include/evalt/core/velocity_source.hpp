#pragma once
/// @file
/// Where the camera's velocity comes from: the depth of a feature is |V_perp| / |flow|, and the
/// thesis takes V as the airspeed along the nose, which wind (a crab, a head or tail wind) and
/// the angle of attack both break. Shared by the pipeline, which chooses, and the traces.

#include <string_view>

#include "evalt/core/enum_names.hpp"

namespace evalt {

/// The configured choice.
enum class VelocitySourceChoice {
  /// The best the slice has: the ground velocity vector, else a speed along the direction
  /// of travel seen in the flow, else the airspeed along the nose.
  automatic,
  ground_velocity,  ///< the telemetry's vn, ve, vd rotated into the camera; else the nose
  flow_direction,   ///< the ground speed (else the airspeed) along the flow's direction; else the nose
  nose,             ///< the thesis: the speed along the nose, tilted by the angle of attack
};

inline constexpr EnumName<VelocitySourceChoice> velocity_source_choice_names[] = {
    {VelocitySourceChoice::automatic, "auto"},
    {VelocitySourceChoice::ground_velocity, "ground-velocity"},
    {VelocitySourceChoice::flow_direction, "flow-direction"},
    {VelocitySourceChoice::nose, "nose"},
};

/// What a slice used.
enum class VelocitySource {
  none,              ///< no estimate was attempted
  ground_velocity,   ///< the telemetry's ground velocity vector
  flow_groundspeed,  ///< the ground speed along the flow's direction of travel
  flow_airspeed,     ///< the airspeed along the flow's direction of travel
  /// The ground speed, or the airspeed, along the direction of travel that earlier slices' flow
  /// calibrated, when this slice's own flow gave no usable direction.
  calibrated_groundspeed,
  calibrated_airspeed,
  nose_groundspeed,  ///< the ground speed along the nose (`altitude.use_groundspeed`)
  nose_airspeed,     ///< the airspeed along the nose (the thesis)
  /// The ground velocity's speed along its direction and this slice's flow's, weighed by
  /// their sigmas (`altitude.fuse_flow_direction`).
  ground_velocity_flow,
};

inline constexpr EnumName<VelocitySource> velocity_source_names[] = {
    {VelocitySource::none, ""},
    {VelocitySource::ground_velocity, "ground-velocity"},
    {VelocitySource::ground_velocity_flow, "ground-velocity-flow"},
    {VelocitySource::flow_groundspeed, "flow-groundspeed"},
    {VelocitySource::flow_airspeed, "flow-airspeed"},
    {VelocitySource::calibrated_groundspeed, "calibrated-groundspeed"},
    {VelocitySource::calibrated_airspeed, "calibrated-airspeed"},
    {VelocitySource::nose_groundspeed, "nose-groundspeed"},
    {VelocitySource::nose_airspeed, "nose-airspeed"},
};

constexpr std::string_view to_string(VelocitySourceChoice c) noexcept {
  return enum_name(velocity_source_choice_names, c);
}
/// "auto", "ground-velocity", "flow-direction" or "nose"; throws `ConfigError` otherwise.
inline VelocitySourceChoice parse_velocity_source_choice(std::string_view name) {
  return parse_enum(velocity_source_choice_names, name, "velocity source");
}
/// The trace's name: "" for `none`.
constexpr std::string_view to_string(VelocitySource s) noexcept { return enum_name(velocity_source_names, s); }
/// Parses a trace's name (the empty name is `none`); throws `ConfigError` otherwise.
inline VelocitySource parse_velocity_source(std::string_view name) {
  return parse_enum(velocity_source_names, name, "velocity source");
}

}  // namespace evalt
