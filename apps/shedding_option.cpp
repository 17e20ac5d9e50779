#include "shedding_option.hpp"

#include <charconv>
#include <cstdint>

#include "evalt/core/error.hpp"

namespace evalt::app {

void add_shedding_option(CLI::App& cli, std::string& value) {
  cli.add_option("--max-events-per-slice", value,
                 "load shedding: accumulate at most N events of a slice, spread over it (0: every event; auto: as "
                 "many as the measured slack allows; default: as the config says)");
}

void apply_shedding_option(PipelineConfig& config, const std::string& value) {
  if (value.empty()) return;
  if (value == "auto") {
    config.auto_shedding = true;
    return;
  }
  std::uint64_t n = 0;
  const auto [end, error] = std::from_chars(value.data(), value.data() + value.size(), n);
  if (error != std::errc{} || end != value.data() + value.size() || n > (std::uint64_t{1} << 40)) {
    throw ConfigError("--max-events-per-slice must be a count of events (0 .. 2^40) or auto, got '" + value + "'");
  }
  config.auto_shedding = false;
  config.shedding.max_events = static_cast<std::size_t>(n);
}

}  // namespace evalt::app
