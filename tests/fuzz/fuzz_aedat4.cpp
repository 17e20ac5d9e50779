// Fuzz target: AEDAT4 files, strict and salvaging, through every reading call. Anything but
// data or an `InputError` (a crash, a sanitizer report, another exception) is a finding, and
// so is another event or error when 2 io threads decode.
#include <cstddef>
#include <cstdint>
#include <cstdlib>

#include "evalt/core/error.hpp"
#include "evalt/io/events/aedat4.hpp"
#include "evalt/io/events/event_file.hpp"
#include "evalt/io/events/event_file_info.hpp"
#include "fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = evalt::fuzz::write_input(data, size, ".aedat4");
  for (const bool salvage : {false, true}) {
    try {
      evalt::Aedat4Reader reader(path, {.salvage = salvage});
      const cv::Size sensor = reader.event_stream() ? reader.event_stream()->resolution : cv::Size();
      evalt::EventBuffer batch;
      std::int64_t last_t = INT64_MIN;
      while (reader.read_events(batch)) {
        for (const evalt::Event& e : batch) {
          // What the reader promises downstream: inside the declared sensor, in time order.
          if ((sensor.width > 0 && (e.x >= sensor.width || e.y >= sensor.height)) || e.t < last_t) std::abort();
          last_t = e.t;
        }
      }
      reader.read_imu();
      reader.read_triggers();
      if (!salvage && reader.damaged_packets() != 0) std::abort();
      (void)reader.salvage_summary();
    } catch (const evalt::InputError&) {}
    std::string summary[2];
    const auto read = [&](int io_threads) {
      try {
        evalt::Aedat4Reader reader(path, {.salvage = salvage, .io_threads = io_threads});
        evalt::fuzz::Reading r =
            evalt::fuzz::read_through([&](evalt::EventBuffer& b) { return reader.read_events(b); });
        summary[io_threads - 1] = reader.salvage_summary();
        return r;
      } catch (const evalt::InputError& e) {
        return evalt::fuzz::Reading{{}, e.what()};
      }
    };
    if (!(read(1) == read(2)) || summary[0] != summary[1]) std::abort();
  }
  for (const evalt::EventFileInfoOptions& options :
       {evalt::EventFileInfoOptions{}, {.decode = true}, {.salvage = true}}) {
    try {
      const evalt::EventFileInfo info = evalt::describe_event_file(path, options);
      (void)evalt::event_file_info_text("f", info);
      (void)evalt::event_file_info_json("f", info);
    } catch (const evalt::InputError&) {}
  }
  try {
    evalt::EventFileReader reader(path, {.salvage = true});
    evalt::EventBuffer batch;
    while (reader.read(batch)) {}
  } catch (const evalt::InputError&) {}
  return 0;
}
