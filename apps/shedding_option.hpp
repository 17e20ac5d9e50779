#pragma once
// `--max-events-per-slice N|auto`, shared by `run`, `live` and `bench`.

#include <string>

#include <CLI/CLI.hpp>

#include "evalt/pipeline/pipeline_config.hpp"

namespace evalt::app {

/// Adds `--max-events-per-slice` to `cli`; `value` stays empty when it is not given.
void add_shedding_option(CLI::App& cli, std::string& value);

/// Sets `config`'s load shedding from the option's `value` (empty: as the config says).
/// Throws `ConfigError` for anything but a count of events or `auto`.
void apply_shedding_option(PipelineConfig& config, const std::string& value);

}  // namespace evalt::app
