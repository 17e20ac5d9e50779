#pragma once
// The fixed parts of an AEDAT4 file that its reader and its writer share.

#include <numbers>
#include <string_view>

namespace evalt::aedat4 {

inline constexpr std::string_view version_line = "#!AER-DAT4.0\r\n";
inline constexpr double g = 9.81;                        // DV's unit of acceleration
inline constexpr double deg = std::numbers::pi / 180.0;  // DV's unit of angular rate, in radians

}  // namespace evalt::aedat4
