// Fuzz target: MCAP files, through every topic and then each topic alone. Anything but
// messages or an `InputError` (a crash, a sanitizer report, another exception) is a finding.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <vector>

#include "evalt/core/error.hpp"
#include "evalt/io/bags/mcap.hpp"
#include "fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = evalt::fuzz::write_input(data, size, ".mcap");
  try {
    // A small chunk bound, so that a damaged size is refused before it costs the fuzzer memory.
    evalt::McapFile file(path, {.max_chunk_bytes = 1 << 20, .max_record_bytes = 1 << 20});
    (void)file.compression();
    evalt::BagMessage m;
    std::int64_t n = 0;
    while (file.next(m)) {
      if (m.topic >= file.topics().size()) std::abort();
      ++n;
    }
    // What the reader promises: a scan counts exactly the messages it then reads.
    if (!file.indexed() && n != file.message_count()) std::abort();
    for (std::size_t t = 0; t < file.topics().size() && t < 4; ++t) {
      const std::size_t one[] = {t};
      file.select(one);
      while (file.next(m)) {
        if (m.topic != t) std::abort();
      }
    }
  } catch (const evalt::InputError&) {}
  return 0;
}
