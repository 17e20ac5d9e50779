// Fuzz target: DV network streams. The first byte says where the rest is cut in two pieces:
// whatever the pieces, the decoder must give the same events and the same error, inside the
// declared sensor and in time order. Anything but events or an `InputError` is a finding.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <span>
#include <string>

#include "evalt/core/error.hpp"
#include "evalt/io/events/aedat4_stream.hpp"

namespace {

struct Decoded {
  evalt::EventBuffer events;
  std::string error;
};

Decoded decode(std::span<const char> bytes, std::size_t cut) {
  Decoded out;
  try {
    evalt::Aedat4StreamDecoder decoder("fuzz", {.max_packet_bytes = 1u << 20});  // inputs are smaller
    evalt::EventBuffer batch;
    for (const std::span<const char> piece : {bytes.first(cut), bytes.subspan(cut)}) {
      decoder.push(piece);
      while (decoder.next(batch)) out.events.insert(out.events.end(), batch.begin(), batch.end());
    }
    if (decoder.has_header()) {
      const cv::Size sensor = decoder.stream().resolution;
      std::int64_t last_t = INT64_MIN;
      for (const evalt::Event& e : out.events) {
        if ((sensor.width > 0 && (e.x >= sensor.width || e.y >= sensor.height)) || e.t < last_t) std::abort();
        last_t = e.t;
      }
    }
  } catch (const evalt::InputError& e) {
    out.error = e.what();
  }
  return out;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const std::span<const char> bytes(reinterpret_cast<const char*>(data) + 1, size - 1);
  const Decoded whole = decode(bytes, bytes.size());
  const Decoded pieces = decode(bytes, data[0] * bytes.size() / 255);
  if (whole.events != pieces.events || whole.error != pieces.error) std::abort();
  return 0;
}
