#pragma once
// `evalt run`'s inputs: a flight folder, its files one by one, a PX4 log or a public dataset,
// opened as one `RecordedFlight`.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>

#include "dataset_options.hpp"
#include "evalt/io/datasets/dataset.hpp"
#include "evalt/io/flights/flight_folder.hpp"
#include "topic_options.hpp"
#include "ulog_options.hpp"

namespace evalt::app {

struct RunInputOptions {
  std::string flight, time_offset;
  FlightFiles files;  // given one by one: these win over the folder's
  std::filesystem::path dataset;
  std::int64_t time_offset_us = 0;
  double tilt_deg = 0;
  bool salvage = false;
  int io_threads = 1;  // decoding AEDAT4 or text events ahead of the pipeline
  UlogOptions ulog;
  TopicOptions topics;
  DatasetCliOptions datasets;
};

/// Adds the input options to `run`.
void add_run_input_options(CLI::App& cli, RunInputOptions& o);

/// What the run reads, opened. `provenance`: where a dataset's streams came from.
struct RunInputs {
  FlightFiles files;
  RecordedFlight flight;
  std::optional<DatasetProvenance> provenance;
};

/// The files the options name, before the run (so that no output replaces one), and then
/// opened. `salvaged` is told what a salvaging read kept. The events decode on at most the
/// cores that the pipeline's threads leave (`io_threads_beside`): `threads` is `--threads`
/// (0: the config's). Throws `ConfigError`, `InputError`.
std::vector<std::filesystem::path> run_input_files(const RunInputOptions& o);
RunInputs open_run_inputs(const RunInputOptions& o, const CLI::App& cli, int threads, std::string& salvaged);

}  // namespace evalt::app
