// Fuzz target: CSV and TXT event files (one reader, told apart by content; the CSV and TXT
// targets differ in their seed corpora). With and without a declared sensor size, and with 2 io
// threads, which must hand out the same events and the same error.
#include <cstddef>
#include <cstdint>
#include <cstdlib>

#include "evalt/core/error.hpp"
#include "evalt/io/events/csv_event_reader.hpp"
#include "evalt/io/events/event_file_info.hpp"
#include "fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = evalt::fuzz::write_input(data, size, EVALT_FUZZ_EXTENSION);
  for (const cv::Size sensor : {cv::Size(0, 0), cv::Size(64, 48)}) {
    try {
      evalt::CsvEventReader reader(path, {.resolution = sensor, .batch_size = 7});
      evalt::EventBuffer batch;
      std::int64_t last_t = INT64_MIN;
      while (reader.read(batch)) {
        for (const evalt::Event& e : batch) {
          if ((sensor.width > 0 && (e.x >= sensor.width || e.y >= sensor.height)) || e.t < last_t || e.polarity > 1)
            std::abort();
          last_t = e.t;
        }
      }
    } catch (const evalt::InputError&) {}
    const auto read = [&](int io_threads) {
      try {
        evalt::CsvEventReader reader(path, {.resolution = sensor, .batch_size = 7, .io_threads = io_threads});
        return evalt::fuzz::read_through([&](evalt::EventBuffer& b) { return reader.read(b); });
      } catch (const evalt::InputError& e) {
        return evalt::fuzz::Reading{{}, e.what()};
      }
    };
    if (!(read(1) == read(2))) std::abort();
  }
  try {
    const evalt::EventFileInfo info = evalt::describe_event_file(path);
    (void)evalt::event_file_info_text("f", info);
    (void)evalt::event_file_info_json("f", info);
  } catch (const evalt::InputError&) {}
  return 0;
}
