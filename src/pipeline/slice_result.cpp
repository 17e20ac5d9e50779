#include "evalt/pipeline/slice_result.hpp"

#include "evalt/core/enum_names.hpp"

namespace evalt {
namespace {

constexpr EnumName<SkipReason> skip_names[] = {
    {SkipReason::none, ""},
    {SkipReason::first_slice, "first slice"},
    {SkipReason::no_events, "no events"},
    {SkipReason::too_few_events, "too few events"},
    {SkipReason::no_features, "no features"},
    {SkipReason::no_vectors, "no vectors"},
    {SkipReason::no_imu, "no imu"},
    {SkipReason::no_telemetry, "no telemetry"},
    {SkipReason::unobservable, "unobservable"},
    {SkipReason::rejected, "rejected"},
};

}  // namespace

std::string_view to_string(SkipReason reason) noexcept { return enum_name(skip_names, reason); }

SkipReason parse_skip_reason(std::string_view name) { return parse_enum(skip_names, name, "skip reason"); }

}  // namespace evalt
