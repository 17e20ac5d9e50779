#include "evalt/io/events/aedat4.hpp"

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstring>
#include <limits>
#include <mutex>
#include <numbers>
#include <set>
#include <string>
#include <system_error>
#include <type_traits>
#include <utility>

#include <flatbuffers/flatbuffers.h>

#if defined(__unix__) || defined(__APPLE__)
#include <pthread.h>
#include <unistd.h>
#endif

#include "aedat4_file.hpp"
#include "aedat4_schema_generated.h"
#include "compression.hpp"
#include "evalt/core/enum_names.hpp"
#include "evalt/core/error.hpp"
#include "io/binary_file.hpp"
#include "io/ordered_work_queue.hpp"
#include "packet_decoding.hpp"
#include "stream_xml.hpp"

namespace evalt {
namespace fb = aedat4::fb;
namespace {

constexpr std::int64_t header_offset = 14;           // the IOHeader's size prefix
constexpr std::size_t max_header_bytes = 64u << 20;  // a header is a few KiB
constexpr std::size_t max_packet_bytes = 1u << 30;   // compressed or not

using aedat4::deg;
using aedat4::g;
using aedat4::verified_root;
using aedat4::version_line;

/// What decoding a packet needs of its own, reused for every packet one thread decodes.
struct PacketDecoder {
  io_detail::ByteBuffer body;
  aedat4::Decompressor decompressor;
};

/// This thread's decoder for event packets. Kept for the thread's life, its buffers are warm
/// for every reader the thread serves: a file opened after another faults in no fresh pages.
PacketDecoder& event_decoder() {
  thread_local PacketDecoder decoder;
  return decoder;
}

/// What a thread's decoder keeps between packets, bytes: a larger packet's buffers (a hostile
/// one may decompress to a gigabyte) are given back once it is decoded.
constexpr std::size_t kept_decoder_bytes = std::size_t{32} << 20;

void trim(PacketDecoder& d) {
  if (d.body.capacity() > kept_decoder_bytes) io_detail::ByteBuffer().swap(d.body);
  d.decompressor.release_beyond(kept_decoder_bytes);
}

/// The slot buffers of closed readers, for the next reader's slots. Freed, buffers of these
/// sizes went back to the system (malloc trims or unmaps them), and the next small file faulted
/// them in again: the bundled flight-tiny file read on 2 threads in 1.9 ms, 0.58 with them kept.
/// At most 16 are kept, 64 MB in all. Never destroyed (a reader may close during the exit), and
/// a fork's child starts with none (another thread may have held the lock).
class SpareEventBuffers {
public:
  static constexpr std::size_t max_buffers = 16, max_bytes = std::size_t{64} << 20;

  static EventBuffer take() {
    Store& s = store();
    std::lock_guard lock(s.mutex);
    if (s.buffers.empty()) return {};
    EventBuffer b = std::move(s.buffers.back());
    s.buffers.pop_back();
    s.bytes -= b.capacity() * sizeof(Event);
    return b;
  }
  static void give(EventBuffer b) noexcept {
    const std::size_t bytes = b.capacity() * sizeof(Event);
    Store& s = store();
    std::lock_guard lock(s.mutex);
    if (bytes == 0 || s.buffers.size() == max_buffers || s.bytes + bytes > max_bytes) return;
    b.clear();
    s.buffers.push_back(std::move(b));  // capacity reserved: does not throw
    s.bytes += bytes;
  }

private:
  struct Store {
    Store() { buffers.reserve(max_buffers); }
    std::mutex mutex;
    std::vector<EventBuffer> buffers;
    std::size_t bytes = 0;
  };
  static Store& store() { return *current(); }
  static Store*& current() {
    static Store* s = [] {
#if defined(__unix__) || defined(__APPLE__)
      pthread_atfork(nullptr, nullptr, [] { current() = new Store; });
#endif
      return new Store;
    }();
    return s;
  }
};

/// An event packet decoded ahead of the reader on a worker thread.
struct DecodedPacket {
  std::size_t packet = 0;  // into State::packets
  EventBuffer events;      // as in the file, up to `problem`'s event
  std::string problem;     // the damage found, raised when the reader reaches the packet
  bool in_order = true;
};

}  // namespace

constexpr EnumName<Aedat4Compression> compression_names[] = {
    {Aedat4Compression::none, "none"},           {Aedat4Compression::lz4, "lz4"},
    {Aedat4Compression::lz4_high, "lz4-high"},   {Aedat4Compression::zstd, "zstd"},
    {Aedat4Compression::zstd_high, "zstd-high"},
};

Aedat4Compression parse_aedat4_compression(std::string_view name) {
  return parse_enum(compression_names, name, "AEDAT4 compression");
}

std::string_view to_string(Aedat4Compression c) noexcept { return enum_name(compression_names, c); }

// ------------------------------------------------------------------------------------------
// Reader

struct Aedat4Reader::State {
  std::string name;
  Config config;
  std::FILE* file = nullptr;
  std::int64_t file_size = 0;
  Aedat4Compression compression = Aedat4Compression::none;
  std::int64_t data_table_position = -1;
  std::int64_t first_packet = 0;
  std::vector<Aedat4Stream> streams;
  std::vector<Aedat4Packet> packets;
  bool has_table = false;
  std::string table_problem;  // why the declared data table was not used (salvage only)
  int event_index = -1, imu_index = -1, trigger_index = -1, frame_index = -1;  // into streams
  std::size_t frame_cursor = 0;                                                // next packet for frames
  std::size_t cursor = 0;                                                      // next packet to look at for events
  std::int64_t skip_before_t = std::numeric_limits<std::int64_t>::min();
  std::int64_t latest_t = std::numeric_limits<std::int64_t>::min();
  std::set<std::int64_t> damaged;  // offsets of the damaged packets: each counted once, however often read
  std::int64_t events_read = 0, event_packets_read = 0;
  PacketDecoder decoder;          // the data table's, frames' and IMU samples'
  mutable std::mutex file_mutex;  // where there is no pread
  // With io_threads > 1: event packets decoded ahead, up to 2 per thread, from `dispatched` on.
  std::vector<DecodedPacket> decoded;
  std::size_t dispatched = 0;
  std::unique_ptr<io_detail::OrderedWorkQueue> ahead;

  ~State() {
    ahead.reset();  // its threads read the file
    for (DecodedPacket& d : decoded) SpareEventBuffers::give(std::move(d.events));
    if (file != nullptr) std::fclose(file);
  }

  [[noreturn]] void fail(std::int64_t offset, const std::string& message) const {
    throw InputError(name, InputError::Unit::byte, offset, message);
  }

  /// Damage at `offset`: an error, or when salvaging a packet skipped and counted.
  void damage(std::int64_t offset, const std::string& message) {
    if (!config.salvage) fail(offset, message);
    damaged.insert(offset);
  }

  void read_exact(std::int64_t offset, std::size_t n, io_detail::ByteBuffer& out) const {
    out.clear();  // overwritten whole: a reallocation copies nothing
    out.resize(n);
    if (offset < 0 || offset > file_size || static_cast<std::int64_t>(n) > file_size - offset) {
      fail(offset, "needs " + std::to_string(n) + " bytes but the file ends at byte " + std::to_string(file_size));
    }
#if defined(__unix__) || defined(__APPLE__)
    // At an offset of its own, with no shared position: the decoding threads read at once (under
    // a lock, the copy out of the page cache, 5-8 % of the reading, was serialised).
    if (static_cast<std::uint64_t>(offset) + n > static_cast<std::uint64_t>(std::numeric_limits<off_t>::max())) {
      fail(offset, "read error: beyond the largest offset this build reads");
    }
    for (std::size_t got = 0; got < n;) {
      const ssize_t r =
          ::pread(fileno(file), out.data() + got, n - got, static_cast<off_t>(offset) + static_cast<off_t>(got));
      if (r < 0 && errno == EINTR) continue;
      if (r < 0) fail(offset, "read error: " + std::generic_category().message(errno));
      if (r == 0)
        fail(offset, "read error: the file ends at byte " + std::to_string(offset + static_cast<std::int64_t>(got)));
      got += static_cast<std::size_t>(r);
    }
#else
    const std::lock_guard lock(file_mutex);
    if (std::fseek(file, static_cast<long>(offset), SEEK_SET) != 0 || std::fread(out.data(), 1, n, file) != n) {
      fail(offset, std::string("read error: ") + std::strerror(errno));
    }
#endif
  }

  void open(const std::filesystem::path& path) {
    file = io_detail::open_seekable(path, name, file_size);
    io_detail::ByteBuffer buf;
    if (file_size < static_cast<std::int64_t>(version_line.size()) + 4) fail(0, "too short for an AEDAT 4.0 file");
    read_exact(0, version_line.size() + 4, buf);
    if (std::string_view(buf.data(), version_line.size()) != version_line) {
      fail(0, "not an AEDAT 4.0 file (expected the line '#!AER-DAT4.0')");
    }
    std::uint32_t header_size = 0;
    std::memcpy(&header_size, buf.data() + version_line.size(), 4);
    if (header_size > max_header_bytes || header_size + 18 > file_size) {
      fail(header_offset, "header size " + std::to_string(header_size) + " runs past the end of the file");
    }
    read_exact(header_offset, header_size + 4, buf);
    const auto* header = verified_root<fb::IoHeader>({buf.data(), buf.size()}, "IOHE");
    if (header == nullptr) fail(header_offset, "damaged IOHeader (flatbuffer 'IOHE' fails verification)");
    const auto c = static_cast<std::int32_t>(header->compression());
    if (c < 0 || c > 4) fail(header_offset, "unknown compression type " + std::to_string(c));
    compression = static_cast<Aedat4Compression>(c);
    data_table_position = header->data_table_position();
    first_packet = header_offset + 4 + header_size;
    const auto parsed = aedat4::parse_stream_xml(header->info_node() ? header->info_node()->string_view() : "");
    if (!parsed) fail(header_offset, "the header's stream description is not readable XML");
    streams = *parsed;
    for (std::size_t i = 0; i < streams.size(); ++i) {
      const auto& s = streams[i];
      if (s.type == "IMUS" && imu_index < 0) imu_index = static_cast<int>(i);
      if (s.type == "TRIG" && trigger_index < 0) trigger_index = static_cast<int>(i);
      if (s.type == "FRME" && frame_index < 0) frame_index = static_cast<int>(i);
      if (s.type != "EVTS" || event_index >= 0) continue;
      if (config.event_stream.empty() || config.event_stream == s.name || config.event_stream == std::to_string(s.id)) {
        event_index = static_cast<int>(i);
      }
    }
    if (!config.event_stream.empty() && event_index < 0) {
      throw InputError(name, "no event stream named '" + config.event_stream + "'");
    }
    index_packets();
  }

  const Aedat4Stream* stream_by_id(std::int32_t id) const {
    for (const auto& s : streams) {
      if (s.id == id) return &s;
    }
    return nullptr;
  }

  /// The packet index: from the data table when the header declares one, else by a linear scan
  /// (position -1: a recording that was never closed has none). A declared
  /// table that is missing or damaged is a truncated or damaged file, and only salvaging reads
  /// on, by scanning what is whole.
  void index_packets() {
    constexpr std::int64_t no_table = -1;
    if (data_table_position == no_table) {
      scan_packets(file_size);
      return;
    }
    std::int64_t at = data_table_position, scan_end = std::min(data_table_position, file_size);
    std::string problem;
    if (data_table_position < first_packet) {
      at = header_offset;
      problem = "damaged header: it puts the data table at byte " + std::to_string(data_table_position) +
                ", before the first packet";
      scan_end = file_size;
    } else if (data_table_position >= file_size) {
      at = file_size;
      problem = "truncated file: it ends here, but its header declares the data table at byte " +
                std::to_string(data_table_position);
    } else {
      problem = read_data_table();
      if (problem.empty()) return;
      problem = "damaged data table: " + problem;
    }
    if (!config.salvage) fail(at, problem + " (--salvage reads the packets that are whole)");
    table_problem = "byte " + std::to_string(at) + ": " + problem;
    scan_packets(scan_end);
  }

  /// Reads the data table and checks every entry against the file; returns what is wrong with
  /// it, empty when it can be trusted.
  std::string read_data_table() {
    std::string_view bytes;
    try {
      read_exact(data_table_position, static_cast<std::size_t>(file_size - data_table_position), decoder.body);
      bytes = decoder.decompressor.run(compression, {decoder.body.data(), decoder.body.size()}, max_packet_bytes);
    } catch (const aedat4::CodecError& e) {
      return std::string("it does not decompress (") + e.what() + ")";
    }
    const auto* table = verified_root<fb::FileDataTable>(bytes, "FTAB");
    if (table == nullptr || table->entries() == nullptr) return "not a valid 'FTAB' flatbuffer";
    std::vector<Aedat4Packet> index;
    index.reserve(table->entries()->size());
    std::int64_t previous_end = first_packet;
    std::int64_t previous_event_t = std::numeric_limits<std::int64_t>::min();
    const std::int32_t event_id = event_index < 0 ? -1 : streams[static_cast<std::size_t>(event_index)].id;
    io_detail::ByteBuffer header;
    for (const fb::FileDataDefinition* d : *table->entries()) {
      const std::string entry = "entry " + std::to_string(index.size()) + ": ";
      if (d == nullptr || d->packet() == nullptr) return entry + "empty";
      const Aedat4Packet p{d->byte_offset(), d->packet()->stream_id(), d->packet()->size(), d->elements(), d->t_start(),
                           d->t_end()};
      // Packets tile the file between the header and the table, in order.
      if (p.body_offset != previous_end + 8) {
        return entry + "packet body at byte " + std::to_string(p.body_offset) +
               ", where the previous one ends at byte " + std::to_string(previous_end);
      }
      if (p.size < 0 || p.size > data_table_position - p.body_offset) {
        return entry + "a packet of " + std::to_string(p.size) + " bytes at byte " + std::to_string(previous_end) +
               " runs into the data table";
      }
      if (stream_by_id(p.stream_id) == nullptr) {
        return entry + "stream id " + std::to_string(p.stream_id) + " is not declared in the header";
      }
      // An element takes a byte at least, and a packet decompresses to at most max_packet_bytes.
      if (p.elements < 0 || p.elements > static_cast<std::int64_t>(max_packet_bytes)) {
        return entry + "impossible element count " + std::to_string(p.elements);
      }
      if (p.elements > 0 && p.t_end < p.t_start) return entry + "the packet ends before it starts";
      if (p.stream_id == event_id && p.elements > 0) {
        if (time_behind(previous_event_t, p.t_start) > static_cast<std::uint64_t>(config.reorder_tolerance_us)) {
          return entry + "event packet starts at " + std::to_string(p.t_start) + " us, before the previous one ended";
        }
        previous_event_t = p.t_end;
      }
      // The packet's own header must say the same.
      read_exact(p.body_offset - 8, 8, header);
      std::int32_t stream = 0, size = 0;
      std::memcpy(&stream, header.data(), 4);
      std::memcpy(&size, header.data() + 4, 4);
      if (stream != p.stream_id || size != p.size) {
        return entry + "says stream " + std::to_string(p.stream_id) + ", " + std::to_string(p.size) +
               " bytes, but the packet header at byte " + std::to_string(previous_end) + " says stream " +
               std::to_string(stream) + ", " + std::to_string(size) + " bytes";
      }
      previous_end = p.body_offset + p.size;
      index.push_back(p);
    }
    if (previous_end != data_table_position) {
      return "its packets end at byte " + std::to_string(previous_end) + ", not where the table starts";
    }
    packets = std::move(index);
    has_table = true;
    return {};
  }

  /// The index by walking packet headers from the first packet up to `end`.
  void scan_packets(std::int64_t end) {
    packets.clear();
    std::int64_t offset = first_packet;
    io_detail::ByteBuffer header;
    while (offset < end) {
      if (end - offset < 8) {
        damage(offset, "truncated packet header (" + std::to_string(end - offset) + " bytes left)");
        break;
      }
      read_exact(offset, 8, header);
      std::int32_t stream = 0, size = 0;
      std::memcpy(&stream, header.data(), 4);
      std::memcpy(&size, header.data() + 4, 4);
      if (size < 0 || size > end - offset - 8) {
        damage(offset, "packet of " + std::to_string(size) + " bytes runs past the end of the data (byte " +
                           std::to_string(end) +
                           "): truncated or corrupt file (--salvage reads the packets before it)");
        break;  // nothing after a broken size can be trusted
      }
      if (stream_by_id(stream) == nullptr) {
        damage(offset, "packet of unknown stream id " + std::to_string(stream) + " (the header does not declare it)");
      } else {
        packets.push_back({offset + 8, stream, size, -1, 0, 0});
      }
      offset += 8 + size;
    }
  }

  /// Decodes packet `p` as a flatbuffer of root T with `identifier`; null, with `problem` said,
  /// when damaged. Touches nothing of the reader's but `decoder`: any thread may decode.
  template <class T>
  const T* decode(const Aedat4Packet& p, const char* identifier, PacketDecoder& decoder, std::string& problem) const {
    read_exact(p.body_offset, static_cast<std::size_t>(p.size), decoder.body);
    try {
      const std::string_view bytes =
          decoder.decompressor.run(compression, {decoder.body.data(), decoder.body.size()}, max_packet_bytes);
      const T* root = verified_root<T>(bytes, identifier);
      if (root == nullptr) problem = std::string("damaged packet: not a valid '") + identifier + "' flatbuffer";
      return root;
    } catch (const aedat4::CodecError& e) {
      problem = std::string("damaged packet: ") + e.what();
    }
    return nullptr;
  }

  /// A decoded packet must hold what its data-table entry says (count, first and last time):
  /// what is wrong, or "". Scanned packets have nothing to agree with.
  template <class Elements>
  static std::string disagreement_with_table(const Aedat4Packet& p, const Elements& elements) {
    const auto count = static_cast<std::int64_t>(elements.size());
    return count == 0 ? disagreement_with_table(p, 0, 0, 0)
                      : disagreement_with_table(p, count, elements.Get(0)->t(), elements.Get(elements.size() - 1)->t());
  }

  static std::string disagreement_with_table(const Aedat4Packet& p, std::int64_t count, std::int64_t t_first,
                                             std::int64_t t_last) {
    if (p.elements < 0) return {};
    if (count == p.elements && (count == 0 || (t_first == p.t_start && t_last == p.t_end))) return {};
    std::string holds = std::to_string(count) + " elements";
    if (count > 0) holds += ", t " + std::to_string(t_first) + ".." + std::to_string(t_last);
    return "damaged packet or data table: the packet holds " + holds + ", the table says " +
           std::to_string(p.elements) + ", t " + std::to_string(p.t_start) + ".." + std::to_string(p.t_end);
  }

  /// The elements of packet `p` decoded as `Packet`, checked against its table entry; null when
  /// it holds none, or is damaged (`problem` says how).
  template <class Packet>
  auto checked_elements(const Aedat4Packet& p, const char* identifier, PacketDecoder& decoder,
                        std::string& problem) const -> decltype(std::declval<Packet>().elements()) {
    const Packet* packet = decode<Packet>(p, identifier, decoder, problem);
    if (packet == nullptr) return nullptr;
    const auto* elements = packet->elements();
    if (elements == nullptr) {  // no vector: no elements, which the table must say too
      problem = disagreement_with_table(p, 0, 0, 0);
      return nullptr;
    }
    if constexpr (std::is_same_v<Packet, fb::EventPacket>) {
      // The verifier aligns a vector's length, not its 8-byte structs; a writer aligns both
      // (our buffers are aligned, so the address tells), and reading a misaligned one is UB.
      if (reinterpret_cast<std::uintptr_t>(elements->data()) % alignof(fb::Event) != 0) {
        problem = "damaged packet: misaligned event vector";
        return nullptr;
      }
    }
    problem = disagreement_with_table(p, *elements);
    return problem.empty() ? elements : nullptr;
  }

  /// `checked_elements` on the calling thread, damage raised (or counted) at once.
  template <class Packet>
  auto checked_elements(const Aedat4Packet& p, const char* identifier) -> decltype(std::declval<Packet>().elements()) {
    std::string problem;
    const auto* elements = checked_elements<Packet>(p, identifier, decoder, problem);
    if (!problem.empty()) damage(p.body_offset - 8, problem);
    return elements;
  }

  /// Appends the events of event packet `p` to `events` as they are in the file; returns the
  /// damage found, or "". Any thread may decode (see `decode`).
  std::string decode_events(const Aedat4Packet& p, PacketDecoder& decoder, EventBuffer& events, bool& in_order) const {
    std::string problem;
    const auto* elements = checked_elements<fb::EventPacket>(p, "EVTS", decoder, problem);
    if (elements == nullptr) return problem;
    const cv::Size resolution = streams[static_cast<std::size_t>(event_index)].resolution;
    return aedat4::convert_events(*elements, resolution, events, in_order);
  }

  /// Takes decoded packet `p` into the stream, in file order: drops what lies before a seek,
  /// clamps what goes back within the tolerance and raises (or counts) its damage. True when
  /// `events` then holds some.
  bool take_events(const Aedat4Packet& p, std::string problem, bool in_order, EventBuffer& events) {
    const Aedat4Stream& s = streams[static_cast<std::size_t>(event_index)];
    aedat4::EventCursor stream_at{s.resolution, config.reorder_tolerance_us, skip_before_t, latest_t};
    // An event that goes back too far comes before the one the decoding stopped at.
    if (std::string order = aedat4::order_events(stream_at, events, 0, in_order); !order.empty()) problem = order;
    if (!problem.empty()) {
      events.clear();
      damage(p.body_offset - 8, problem);
      return false;
    }
    if (events.empty()) return false;
    latest_t = stream_at.latest_t;
    events_read += static_cast<std::int64_t>(events.size());
    ++event_packets_read;
    return true;
  }

  bool read_events(EventBuffer& batch) {
    batch.clear();
    if (event_index < 0) return false;
    if (config.io_threads > 1) return read_events_ahead(batch);
    const std::int32_t id = streams[static_cast<std::size_t>(event_index)].id;
    while (cursor < packets.size()) {
      const Aedat4Packet& p = packets[cursor++];
      if (p.stream_id != id) continue;
      bool in_order = true;
      std::string problem = decode_events(p, event_decoder(), batch, in_order);
      trim(event_decoder());
      if (take_events(p, std::move(problem), in_order, batch)) return true;
    }
    return false;
  }

  /// `read_events` with packets decoded on `config.io_threads` threads, taken in file order.
  bool read_events_ahead(EventBuffer& batch) {
    const std::int32_t id = streams[static_cast<std::size_t>(event_index)].id;
    if (!ahead) {
      const auto threads = static_cast<std::size_t>(config.io_threads);  // the calling one among them
      decoded.resize(2 * threads);
      // Sized here, the slots' buffers come from a closed reader's or the calling thread's heap
      // (a decoding thread's heap gave them back, to fault them in again). The table's counts
      // are a hint, bounded by the bytes the file holds for the packet and by 64 MB over all
      // the slots; a larger packet grows its slot as it decodes.
      const auto most_per_slot =
          static_cast<std::int64_t>(SpareEventBuffers::max_bytes / sizeof(Event) / decoded.size());
      std::int64_t most_events = 0;
      for (const Aedat4Packet& p : packets) {
        if (p.stream_id != id) continue;
        most_events = std::max(most_events, std::min({p.elements, std::int64_t{p.size}, most_per_slot}));
      }
      for (DecodedPacket& d : decoded) {
        d.events = SpareEventBuffers::take();
        d.events.reserve(static_cast<std::size_t>(most_events));
      }
      dispatched = cursor;
      ahead = std::make_unique<io_detail::OrderedWorkQueue>(threads - 1, decoded.size(), [this](std::size_t slot) {
        DecodedPacket& d = decoded[slot];
        d.events.clear();
        d.in_order = true;
        d.problem = decode_events(packets[d.packet], event_decoder(), d.events, d.in_order);
        trim(event_decoder());
      });
    }
    for (;;) {
      for (; !ahead->full() && dispatched < packets.size(); ++dispatched) {
        if (packets[dispatched].stream_id != id) continue;
        decoded[ahead->next_slot()].packet = dispatched;
        ahead->submit();
      }
      if (ahead->in_flight() == 0) {
        cursor = packets.size();
        return false;
      }
      DecodedPacket& d = decoded[ahead->take()];
      cursor = d.packet + 1;
      std::swap(batch, d.events);  // the slot keeps the caller's old buffer for its next packet
      if (take_events(packets[d.packet], std::move(d.problem), d.in_order, batch)) return true;
    }
  }

  void seek_events(std::int64_t t) {
    cursor = 0;
    events_read = event_packets_read = 0;
    latest_t = std::numeric_limits<std::int64_t>::min();
    skip_before_t = t;
    if (ahead) ahead->clear();
    dispatched = 0;
    if (!has_table || event_index < 0) return;
    const std::int32_t id = streams[static_cast<std::size_t>(event_index)].id;
    while (cursor < packets.size() && (packets[cursor].stream_id != id || packets[cursor].t_end < t)) ++cursor;
    dispatched = cursor;
  }

  std::vector<ImuSample> read_imu() {
    std::vector<ImuSample> out;
    if (imu_index < 0) return out;
    const std::int32_t id = streams[static_cast<std::size_t>(imu_index)].id;
    for (const Aedat4Packet& p : packets) {
      if (p.stream_id != id) continue;
      const auto* elements = checked_elements<fb::ImuPacket>(p, "IMUS");
      if (elements == nullptr) continue;
      for (const fb::Imu* s : *elements) {
        out.push_back({s->t(), s->gyro_x() * deg, s->gyro_y() * deg, s->gyro_z() * deg, s->accel_x() * g,
                       s->accel_y() * g, s->accel_z() * g});
        if (const std::string why = implausible(out.back()); !why.empty()) fail(p.body_offset, "IMU sample: " + why);
      }
    }
    std::stable_sort(out.begin(), out.end(), [](const ImuSample& a, const ImuSample& b) { return a.t < b.t; });
    return out;
  }

  std::vector<Aedat4Trigger> read_triggers() {
    std::vector<Aedat4Trigger> out;
    if (trigger_index < 0) return out;
    const std::int32_t id = streams[static_cast<std::size_t>(trigger_index)].id;
    for (const Aedat4Packet& p : packets) {
      if (p.stream_id != id) continue;
      const auto* elements = checked_elements<fb::TriggerPacket>(p, "TRIG");
      if (elements == nullptr) continue;
      for (const fb::Trigger* t : *elements) out.push_back({t->t(), t->type()});
    }
    return out;
  }

  bool read_frame(Aedat4Frame& out) {
    if (frame_index < 0) return false;
    const Aedat4Stream& s = streams[static_cast<std::size_t>(frame_index)];
    while (frame_cursor < packets.size()) {
      const Aedat4Packet& p = packets[frame_cursor++];
      if (p.stream_id != s.id) continue;
      std::string problem;
      const fb::Frame* f = decode<fb::Frame>(p, "FRME", decoder, problem);
      if (f == nullptr) {
        damage(p.body_offset - 8, problem);
        continue;
      }
      const std::int64_t at = p.body_offset - 8;
      int depth = CV_8U, channels = 1;
      switch (f->format()) {
        case 0:
          break;
        case 2:
          depth = CV_16U;
          break;
        case 16:
          channels = 3;
          break;
        case 18:
          depth = CV_16U, channels = 3;
          break;
        case 24:
          channels = 4;
          break;
        case 26:
          depth = CV_16U, channels = 4;
          break;
        default:
          damage(at, "damaged frame: unknown pixel format " + std::to_string(f->format()));
          continue;
      }
      const int w = f->width(), h = f->height(), x0 = f->offset_x(), y0 = f->offset_y();
      const cv::Size limit = s.resolution;
      if (w <= 0 || h <= 0 || x0 < 0 || y0 < 0 ||
          (limit.width > 0 && (x0 + w > limit.width || y0 + h > limit.height))) {
        damage(at, "damaged frame: " + std::to_string(w) + "x" + std::to_string(h) + " at (" + std::to_string(x0) +
                       ", " + std::to_string(y0) + ") does not fit the " + std::to_string(limit.width) + "x" +
                       std::to_string(limit.height) + " sensor");
        continue;
      }
      const std::size_t bytes = static_cast<std::size_t>(w) * static_cast<std::size_t>(h) *
                                static_cast<std::size_t>(channels) * (depth == CV_16U ? 2u : 1u);
      if (f->pixels() == nullptr || f->pixels()->size() != bytes) {
        damage(at, "damaged frame: " + std::to_string(f->pixels() ? f->pixels()->size() : 0) + " pixel bytes for " +
                       std::to_string(bytes));
        continue;
      }
      out.t = f->t();
      out.exposure_begin_t = f->exposure_begin_t();
      out.exposure_end_t = f->exposure_end_t();
      out.offset = {x0, y0};
      out.image.create(h, w, CV_MAKETYPE(depth, channels));  // reused when the size repeats
      std::memcpy(out.image.data, f->pixels()->data(), bytes);
      return true;
    }
    return false;
  }

  std::string salvage_summary() const {
    const auto damaged_count = static_cast<std::int64_t>(damaged.size());
    if (table_problem.empty() && damaged_count == 0) return {};
    std::string s = "salvaged " + std::to_string(events_read) + " events from " + std::to_string(event_packets_read) +
                    " whole event packets";
    if (!table_problem.empty()) s += "; " + table_problem + ", so the packets were found by a linear scan";
    if (damaged_count > 0) {
      s += "; " + std::to_string(damaged_count) + (damaged_count == 1 ? " damaged packet" : " damaged packets") +
           " skipped";
    }
    return s;
  }
};

Aedat4Reader::Aedat4Reader(const std::filesystem::path& path, Config config) : state_(std::make_unique<State>()) {
  if (config.reorder_tolerance_us < 0) throw ConfigError("Aedat4Reader: reorder_tolerance_us must be >= 0");
  io_detail::check_io_threads("Aedat4Reader", config.io_threads);
  state_->name = path.string();
  state_->config = std::move(config);
  state_->open(path);
}
Aedat4Reader::~Aedat4Reader() = default;
Aedat4Reader::Aedat4Reader(Aedat4Reader&&) noexcept = default;
Aedat4Reader& Aedat4Reader::operator=(Aedat4Reader&&) noexcept = default;

const std::vector<Aedat4Stream>& Aedat4Reader::streams() const noexcept { return state_->streams; }
Aedat4Compression Aedat4Reader::compression() const noexcept { return state_->compression; }
const std::vector<Aedat4Packet>& Aedat4Reader::packets() const noexcept { return state_->packets; }
bool Aedat4Reader::has_data_table() const noexcept { return state_->has_table; }
const Aedat4Stream* Aedat4Reader::event_stream() const noexcept {
  return state_->event_index < 0 ? nullptr : &state_->streams[static_cast<std::size_t>(state_->event_index)];
}
const Aedat4Stream* Aedat4Reader::imu_stream() const noexcept {
  return state_->imu_index < 0 ? nullptr : &state_->streams[static_cast<std::size_t>(state_->imu_index)];
}
bool Aedat4Reader::read_events(EventBuffer& batch) { return state_->read_events(batch); }
void Aedat4Reader::seek_events(std::int64_t t_us) { state_->seek_events(t_us); }
std::vector<ImuSample> Aedat4Reader::read_imu() { return state_->read_imu(); }
std::vector<Aedat4Trigger> Aedat4Reader::read_triggers() { return state_->read_triggers(); }
bool Aedat4Reader::read_frame(Aedat4Frame& frame) { return state_->read_frame(frame); }
std::int64_t Aedat4Reader::damaged_packets() const noexcept {
  return static_cast<std::int64_t>(state_->damaged.size());
}
std::string Aedat4Reader::salvage_summary() const { return state_->salvage_summary(); }

}  // namespace evalt
