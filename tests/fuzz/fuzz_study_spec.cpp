// Fuzz target: study specs (read and checked; nothing runs).
#include <cstddef>
#include <cstdint>

#include "evalt/core/error.hpp"
#include "evalt/study/study.hpp"
#include "fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = evalt::fuzz::write_input(data, size, ".yaml");
  try {
    const evalt::StudySpec spec = evalt::read_study_spec(path);
    if (spec.flights.empty() || spec.variants.empty()) std::abort();  // a spec read has both
  } catch (const evalt::InputError&) {}
  return 0;
}
