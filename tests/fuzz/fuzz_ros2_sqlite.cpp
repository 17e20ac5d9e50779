// Fuzz target: a rosbag2 `.db3` on its own. Most of what this reaches is SQLite's own file
// parsing (fuzzed by SQLite's authors far more); the target checks evalt's use of it: a
// damaged database must end in an `InputError`, never a crash.
#include <cstddef>
#include <cstdint>
#include <cstdlib>

#include "evalt/core/error.hpp"
#include "evalt/io/bags/ros2_sqlite.hpp"
#include "fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = evalt::fuzz::write_input(data, size, ".db3");
  for (const bool by_timestamp : {true, false}) {
    try {
      evalt::Ros2SqliteBag bag(path, {.order_by_timestamp = by_timestamp});
      evalt::BagMessage m;
      while (bag.next(m)) {
        if (m.topic >= bag.topics().size()) std::abort();
      }
    } catch (const evalt::InputError&) {}
  }
  return 0;
}
