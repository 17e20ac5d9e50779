// Fuzz target: Prophesee RAW files, strict and salvaging, small and large batches; and the
// EVT 3.0 decoder alone, whole and in two pieces. Anything but data or an `InputError` is a
// finding, as is an event outside the sensor or out of order, or two pieces that decode
// otherwise than the whole.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <optional>
#include <span>
#include <string>

#include "evalt/core/error.hpp"
#include "evalt/io/events/evt3_decoder.hpp"
#include "evalt/io/events/prophesee_raw.hpp"
#include "fuzz_input.hpp"

namespace {

void check(const evalt::EventBuffer& batch, cv::Size sensor, std::int64_t& last_t) {
  for (const evalt::Event& e : batch) {
    if (e.x >= sensor.width || e.y >= sensor.height || e.t < last_t || e.polarity > 1) std::abort();
    last_t = e.t;
  }
}

// The events, or the error's offset, of decoding `bytes` as EVT 3.0 in pieces cut at `cut`.
struct Outcome {
  evalt::EventBuffer events;
  std::optional<std::int64_t> error_at;
};

Outcome decode_evt3(std::span<const std::uint8_t> bytes, std::size_t cut) {
  Outcome out;
  evalt::Evt3Decoder decoder("f", {{640, 480}, 1000});
  try {
    decoder.decode(bytes.first(cut), out.events);
    decoder.decode(bytes.subspan(cut), out.events);
  } catch (const evalt::InputError& e) {
    out.error_at = e.position();
    // Events up to the bad word stay appended; what follows depends on the cut, so compare
    // only up to the error.
  }
  return out;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = evalt::fuzz::write_input(data, size, ".raw");
  for (const bool salvage : {false, true}) {
    for (const std::size_t batch_size : {std::size_t{1} << 16, std::size_t{3}}) {
      try {
        evalt::PropheseeRawReader reader(path, {.salvage = salvage, .batch_size = batch_size});
        const cv::Size sensor = reader.resolution();
        evalt::EventBuffer batch;
        std::int64_t last_t = INT64_MIN, n = 0;
        while (reader.read(batch)) {
          if (batch.empty() || batch.size() > std::max<std::size_t>(batch_size, 32)) std::abort();
          check(batch, sensor, last_t);
          n += static_cast<std::int64_t>(batch.size());
        }
        if (reader.counts().events != n) std::abort();
        (void)reader.summary();
        if (!salvage && !reader.salvage_summary().empty()) std::abort();
      } catch (const evalt::InputError&) {}
    }
  }
  const std::span<const std::uint8_t> bytes(data, size);
  const Outcome whole = decode_evt3(bytes, 0);
  const Outcome split = decode_evt3(bytes, size == 0 ? 0 : data[0] % (size + 1));
  if (whole.error_at != split.error_at) std::abort();
  if (!whole.error_at && whole.events != split.events) std::abort();
  std::int64_t last_t = INT64_MIN;
  check(whole.events, {640, 480}, last_t);
  (void)evalt::is_prophesee_raw(bytes);
  return 0;
}
