#include <cstdint>
#include <cstring>
#include <string>
#include <utility>

#include <flatbuffers/flatbuffers.h>

#include "aedat4_file.hpp"
#include "aedat4_schema_generated.h"
#include "compression.hpp"
#include "evalt/core/error.hpp"
#include "evalt/io/events/aedat4.hpp"
#include "stream_xml.hpp"

namespace evalt {
namespace fb = aedat4::fb;
using aedat4::deg;
using aedat4::g;
using aedat4::version_line;

namespace {

std::string header_bytes(Aedat4Compression compression, std::int64_t table_position, const std::string& xml) {
  flatbuffers::FlatBufferBuilder b(xml.size() + 256);
  b.ForceDefaults(true);  // every field present: the patched header keeps its size
  const auto info = b.CreateString(xml);
  const auto root = fb::CreateIoHeader(b, static_cast<fb::Compression>(compression), table_position, info);
  b.FinishSizePrefixed(root, "IOHE");
  return {reinterpret_cast<const char*>(b.GetBufferPointer()), b.GetSize()};
}

}  // namespace

Aedat4Writer::Aedat4Writer(const std::filesystem::path& path, Config config)
    : config_(std::move(config)),
      file_(path),
      compressor_(std::make_unique<aedat4::Compressor>(config_.frame_checksums)) {
  // The header's data-table position is patched in at the end.
  if (!file_.seekable()) throw InputError(path.string(), "AEDAT4 output must be a regular file, not a stream");
  if (config_.events_per_packet < 1) throw ConfigError("Aedat4Writer: events_per_packet must be >= 1");
  if (config_.resolution.width < 1 || config_.resolution.height < 1 || config_.resolution.width > 32767 ||
      config_.resolution.height > 32767) {
    throw ConfigError("Aedat4Writer: resolution must be 1..32767 on each side");
  }
  std::vector<Aedat4Stream> streams{{0, "events", "EVTS", config_.resolution, config_.source}};
  if (config_.with_imu_stream) streams.push_back({1, "imu", "IMUS", {0, 0}, config_.source});
  const std::string xml = aedat4::make_stream_xml(streams, config_.compression);
  const std::string header = header_bytes(config_.compression, 0, xml);
  file_.write(version_line);
  file_.write(header);
  header_size_ = static_cast<std::int64_t>(header.size());
  position_ = static_cast<std::int64_t>(version_line.size()) + header_size_;
  pending_.reserve(config_.events_per_packet);
}

Aedat4Writer::~Aedat4Writer() = default;

void Aedat4Writer::write_events(EventView events) {
  for (const Event& e : events) {
    pending_.push_back(e);
    if (pending_.size() >= config_.events_per_packet) flush_events();
  }
}

void Aedat4Writer::flush_events() {
  if (pending_.empty()) return;
  flatbuffers::FlatBufferBuilder b(pending_.size() * 16 + 64);
  fb::Event* out = nullptr;
  const auto vec = b.CreateUninitializedVectorOfStructs(pending_.size(), &out);
  for (const Event& e : pending_) {
    *out++ = fb::Event(e.t, static_cast<std::int16_t>(e.x), static_cast<std::int16_t>(e.y), e.polarity != 0);
  }
  b.FinishSizePrefixed(fb::CreateEventPacket(b, vec), "EVTS");
  write_packet(0, {reinterpret_cast<const char*>(b.GetBufferPointer()), b.GetSize()},
               static_cast<std::int64_t>(pending_.size()), pending_.front().t, pending_.back().t);
  pending_.clear();
}

void Aedat4Writer::write_imu(std::span<const ImuSample> samples) {
  if (!config_.with_imu_stream) throw ConfigError("Aedat4Writer: write_imu without an IMU stream");
  if (samples.empty()) return;
  flatbuffers::FlatBufferBuilder b(samples.size() * 64 + 64);
  std::vector<flatbuffers::Offset<fb::Imu>> items;
  items.reserve(samples.size());
  for (const ImuSample& s : samples) {
    items.push_back(fb::CreateImu(b, s.t, 0.0f, static_cast<float>(s.ax / g), static_cast<float>(s.ay / g),
                                  static_cast<float>(s.az / g), static_cast<float>(s.gx / deg),
                                  static_cast<float>(s.gy / deg), static_cast<float>(s.gz / deg)));
  }
  b.FinishSizePrefixed(fb::CreateImuPacket(b, b.CreateVector(items)), "IMUS");
  write_packet(1, {reinterpret_cast<const char*>(b.GetBufferPointer()), b.GetSize()},
               static_cast<std::int64_t>(samples.size()), samples.front().t, samples.back().t);
}

void Aedat4Writer::write_packet(std::int32_t stream, std::string_view flatbuffer, std::int64_t elements,
                                std::int64_t t0, std::int64_t t1) {
  try {
    compressor_->run(config_.compression, flatbuffer, compressed_);
  } catch (const aedat4::CodecError& e) {
    throw Error(std::string("AEDAT4 compression failed: ") + e.what());
  }
  const auto size = static_cast<std::int32_t>(compressed_.size());
  char header[8];
  std::memcpy(header, &stream, 4);
  std::memcpy(header + 4, &size, 4);
  file_.write({header, 8});
  file_.write({compressed_.data(), compressed_.size()});
  table_.push_back({position_ + 8, stream, size, elements, t0, t1});
  position_ += 8 + size;
}

void Aedat4Writer::close() {
  flush_events();
  flatbuffers::FlatBufferBuilder b(table_.size() * 64 + 64);
  std::vector<flatbuffers::Offset<fb::FileDataDefinition>> entries;
  entries.reserve(table_.size());
  for (const Aedat4Packet& p : table_) {
    const fb::PacketHeader header(p.stream_id, p.size);
    entries.push_back(fb::CreateFileDataDefinition(b, p.body_offset, &header, p.elements, p.t_start, p.t_end));
  }
  b.FinishSizePrefixed(fb::CreateFileDataTable(b, b.CreateVector(entries)), "FTAB");
  compressor_->run(config_.compression, {reinterpret_cast<const char*>(b.GetBufferPointer()), b.GetSize()},
                   compressed_);
  const std::int64_t table_position = position_;
  file_.write({compressed_.data(), compressed_.size()});
  // Patch the header now that the table's position is known: same fields, same size.
  std::vector<Aedat4Stream> streams{{0, "events", "EVTS", config_.resolution, config_.source}};
  if (config_.with_imu_stream) streams.push_back({1, "imu", "IMUS", {0, 0}, config_.source});
  const std::string header =
      header_bytes(config_.compression, table_position, aedat4::make_stream_xml(streams, config_.compression));
  if (static_cast<std::int64_t>(header.size()) != header_size_) throw Error("Aedat4Writer: header size changed");
  file_.write_at(static_cast<std::int64_t>(version_line.size()), header);
  file_.commit();
}

}  // namespace evalt
