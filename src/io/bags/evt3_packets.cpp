#include "evalt/io/bags/evt3_packets.hpp"

#include <optional>
#include <utility>

#include "evalt/core/error.hpp"
#include "evalt/io/events/evt3_decoder.hpp"

namespace evalt {

namespace {

class Evt3Packets final : public PacketEventDecoder {
public:
  explicit Evt3Packets(std::string source) : source_(std::move(source)) {}

  void decode(const EventPacketFields& packet, EventBuffer& out) override {
    if (!decoder_) {
      if (packet.width == 0 || packet.height == 0 || packet.width > 65535 || packet.height > 65535) {
        throw InputError(source_, "an evt3 EventPacket declares a sensor of " + std::to_string(packet.width) + "x" +
                                      std::to_string(packet.height));
      }
      const cv::Size size(static_cast<int>(packet.width), static_cast<int>(packet.height));
      decoder_.emplace(source_, EvtDecoderConfig{.resolution = size});
    }
    const std::size_t first = out.size();
    decoder_->decode(packet.events, out);
    if (!offset_us_ && out.size() > first) offset_us_ = packet.stamp_us - out[first].t;
    if (!offset_us_) return;
    for (std::size_t i = first; i < out.size(); ++i) {
      // Sensor times are small and the stamp a ROS time: far from int64's ends, unless damaged.
      if (__builtin_add_overflow(out[i].t, *offset_us_, &out[i].t))
        throw InputError(source_, "an event's time is beyond int64 on the bag's clock");
    }
  }

  void reset() override {
    decoder_.reset();
    offset_us_.reset();
  }

private:
  std::string source_;
  std::optional<Evt3Decoder> decoder_;
  std::optional<std::int64_t> offset_us_;
};

}  // namespace

std::shared_ptr<PacketEventDecoder> make_evt3_packet_decoder(std::string source) {
  return std::make_shared<Evt3Packets>(std::move(source));
}

}  // namespace evalt
