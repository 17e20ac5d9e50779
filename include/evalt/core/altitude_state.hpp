#pragma once
/// @file
/// What the output says about a slice's altitude: shared by the output filter, which decides it,
/// and the traces and metrics, which count it.

#include <string_view>

#include "evalt/core/enum_names.hpp"

namespace evalt {

enum class AltitudeState {
  none,   ///< no altitude: the filter has not started, or held past its limit
  fresh,  ///< an estimate of this slice was accepted
  held,   ///< no accepted estimate this slice: held or predicted, within the limit
};

inline constexpr EnumName<AltitudeState> altitude_state_names[] = {
    {AltitudeState::none, "none"},
    {AltitudeState::fresh, "fresh"},
    {AltitudeState::held, "held"},
};

/// "none", "fresh", "held".
constexpr std::string_view to_string(AltitudeState state) noexcept { return enum_name(altitude_state_names, state); }

/// Parses a name of `to_string`; throws `ConfigError` otherwise.
inline AltitudeState parse_altitude_state(std::string_view name) {
  return parse_enum(altitude_state_names, name, "altitude state");
}

}  // namespace evalt
