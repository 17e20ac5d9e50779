// Fuzz target: camera YAML files.
#include <cstddef>
#include <cstdint>

#include "evalt/core/error.hpp"
#include "evalt/io/calibration/camera_yaml.hpp"
#include "fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = evalt::fuzz::write_input(data, size, ".yaml");
  try {
    (void)evalt::read_camera_yaml(path);
  } catch (const evalt::InputError&) {}
  return 0;
}
