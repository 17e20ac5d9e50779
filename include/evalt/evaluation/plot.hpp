#pragma once
/// @file
/// The altitude plot of a run (thesis figures 4.21 and 5.12).

#include <filesystem>
#include <span>
#include <string>

#include "evalt/core/samples.hpp"
#include "evalt/evaluation/trace.hpp"

namespace evalt {

/// Draws the altitude (raw, filtered, truth), the window and the slack over time into a PNG,
/// three stacked panels sharing the time axis. Throws `InputError` when the file cannot be
/// written.
void write_altitude_plot(const std::filesystem::path& path, std::span<const TraceRow> trace,
                         std::span<const GroundTruthSample> truth, const std::string& title);

}  // namespace evalt
