#pragma once
// Internal to the study's spec reader: what reading the YAML (study_spec.cpp) and building the
// flight and variant grids from it (study_grid.cpp) share.

#include <filesystem>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "evalt/core/error.hpp"
#include "evalt/study/study.hpp"

namespace evalt::study_detail {

/// Where a spec node is, for messages.
struct Where {
  const std::string& file;
  [[noreturn]] void fail(const YAML::Node& at, const std::string& message) const {
    const YAML::Mark m = at.Mark();
    if (m.is_null()) throw InputError(file, message);
    throw InputError(file, m.line + 1, m.column + 1, message);
  }
};

/// The entries of a map node in the file's order, refusing a repeated key.
std::vector<std::pair<std::string, YAML::Node>> entries(const Where& where, const YAML::Node& map,
                                                        const std::string& what);

/// FNV-1a, 64 bits, as 16 hex digits: a stable name for a text (a cell's settings, a spec).
std::string content_id(std::string_view text);

/// `x` as the text that reads back to it (%.17g): one value, one text, in messages and ids.
std::string canonical(double x);

/// Sets one flight key of `flight` from `v`; returns the value's canonical text.
std::string set_flight_key(const Where& where, const std::filesystem::path& spec_dir, const std::string& key,
                           const YAML::Node& v, StudyFlight& flight);

/// One block of flights as the spec gives it: each key with the values it takes, in the spec's
/// order.
using FlightGrid = std::vector<std::pair<std::string, std::vector<YAML::Node>>>;

/// Adds every flight of `grid` to `spec`, the first key varying slowest, each checked as a
/// whole (keys that exclude one another, a camera that can be built) and named by the hash of
/// its settings. `block` is the grid's node, for messages.
void add_flights(const Where& where, const std::filesystem::path& spec_dir, const YAML::Node& block,
                 const FlightGrid& grid, StudySpec& spec);

/// Adds the variant `name` (config overrides `node`) to `spec`: one per combination of the
/// lists in `node`, the last list varying fastest, each named by the hash of its overrides.
void add_variants(const Where& where, const std::string& name, const YAML::Node& node, StudySpec& spec);

}  // namespace evalt::study_detail
