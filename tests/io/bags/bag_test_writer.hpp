#pragma once
// Test-only writers: ROS 1 bags (format 2.0) record by record, and message payloads in ROS 1's
// packed layout or CDR, so that the tests can build exactly the bytes they mean, damage included.

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include <bzlib.h>
#include <lz4frame.h>

namespace evalt::test {

using Bytes = std::vector<std::uint8_t>;

inline void put_u32(Bytes& b, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) b.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
}
inline void put_u64(Bytes& b, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) b.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
}
inline Bytes u32_bytes(std::uint32_t v) {
  Bytes b;
  put_u32(b, v);
  return b;
}
inline Bytes u64_bytes(std::uint64_t v) {
  Bytes b;
  put_u64(b, v);
  return b;
}
inline Bytes time_bytes(std::uint64_t ns) {
  Bytes b;
  put_u32(b, static_cast<std::uint32_t>(ns / 1'000'000'000));
  put_u32(b, static_cast<std::uint32_t>(ns % 1'000'000'000));
  return b;
}
inline Bytes text_bytes(const std::string& s) { return Bytes(s.begin(), s.end()); }

/// A record header: fields `name=value`, each after its uint32 length.
struct Fields {
  Bytes bytes;
  Fields& add(const std::string& name, const Bytes& value) {
    put_u32(bytes, static_cast<std::uint32_t>(name.size() + 1 + value.size()));
    bytes.insert(bytes.end(), name.begin(), name.end());
    bytes.push_back('=');
    bytes.insert(bytes.end(), value.begin(), value.end());
    return *this;
  }
  Fields& op(std::uint8_t op) { return add("op", Bytes{op}); }
};

/// header length, header, data length, data.
inline void put_record(Bytes& out, const Fields& header, const Bytes& data) {
  put_u32(out, static_cast<std::uint32_t>(header.bytes.size()));
  out.insert(out.end(), header.bytes.begin(), header.bytes.end());
  put_u32(out, static_cast<std::uint32_t>(data.size()));
  out.insert(out.end(), data.begin(), data.end());
}

struct BagConnection {
  std::uint32_t id = 0;
  std::string topic, type, md5sum, definition;
};

struct BagMessageOut {
  std::uint32_t connection = 0;
  std::uint64_t time_ns = 0;
  Bytes payload;
};

/// A ROS 1 bag as rosbag writes one: bag header padded to 4096 bytes, chunks (each followed
/// by its index data records), then the connections and chunk infos at index_pos.
struct Ros1BagWriter {
  std::string compression = "none";  // none, bz2, lz4
  std::vector<BagConnection> connections;
  std::vector<std::vector<BagMessageOut>> chunks;
  bool write_index = true;  // false: index_pos 0 and no index section, as a recording cut off

  Bytes connection_record(const BagConnection& c) const {
    Fields h;
    h.op(0x07).add("conn", u32_bytes(c.id)).add("topic", text_bytes(c.topic));
    Fields d;
    d.add("topic", text_bytes(c.topic)).add("type", text_bytes(c.type)).add("md5sum", text_bytes(c.md5sum));
    d.add("message_definition", text_bytes(c.definition));
    Bytes out;
    put_record(out, h, d.bytes);
    return out;
  }

  Bytes compress(const Bytes& in) const {
    if (compression == "none") return in;
    if (compression == "lz4") {
      LZ4F_preferences_t prefs{};
      prefs.frameInfo.contentChecksumFlag = LZ4F_contentChecksumEnabled;  // as roslz4 writes
      prefs.frameInfo.blockSizeID = LZ4F_max64KB;
      Bytes out(LZ4F_compressFrameBound(in.size(), &prefs));
      const std::size_t n = LZ4F_compressFrame(out.data(), out.size(), in.data(), in.size(), &prefs);
      if (LZ4F_isError(n)) throw std::runtime_error("lz4");
      out.resize(n);
      return out;
    }
    Bytes out(in.size() + in.size() / 100 + 600);
    unsigned int n = static_cast<unsigned int>(out.size());
    if (BZ2_bzBuffToBuffCompress(reinterpret_cast<char*>(out.data()), &n,
                                 const_cast<char*>(reinterpret_cast<const char*>(in.data())),
                                 static_cast<unsigned int>(in.size()), 9, 0, 0) != BZ_OK)
      throw std::runtime_error("bz2");
    out.resize(n);
    return out;
  }

  Bytes bytes() const {
    Bytes out(text_bytes("#ROSBAG V2.0\n"));
    const std::size_t header_at = out.size();
    auto bag_header = [&](std::uint64_t index_pos) {
      Fields h;
      h.op(0x03).add("index_pos", u64_bytes(index_pos));
      h.add("conn_count", u32_bytes(static_cast<std::uint32_t>(connections.size())));
      h.add("chunk_count", u32_bytes(static_cast<std::uint32_t>(chunks.size())));
      Bytes record;
      put_record(record, h, Bytes(4096 - 8 - h.bytes.size(), ' '));
      return record;
    };
    Bytes header = bag_header(0);
    out.insert(out.end(), header.begin(), header.end());
    std::set<std::uint32_t> written;
    struct Info {
      std::uint64_t pos, start, end;
      std::map<std::uint32_t, std::uint32_t> counts;
    };
    std::vector<Info> infos;
    for (const auto& chunk : chunks) {
      Bytes inner;
      Info info{out.size(), ~0ull, 0, {}};
      std::map<std::uint32_t, std::vector<std::pair<std::uint64_t, std::uint32_t>>> index;
      for (const BagMessageOut& m : chunk) {
        if (written.insert(m.connection).second)
          for (const BagConnection& c : connections)
            if (c.id == m.connection) {
              const Bytes r = connection_record(c);
              inner.insert(inner.end(), r.begin(), r.end());
            }
        index[m.connection].emplace_back(m.time_ns, static_cast<std::uint32_t>(inner.size()));
        Fields h;
        h.op(0x02).add("conn", u32_bytes(m.connection)).add("time", time_bytes(m.time_ns));
        put_record(inner, h, m.payload);
        ++info.counts[m.connection];
        info.start = std::min(info.start, m.time_ns), info.end = std::max(info.end, m.time_ns);
      }
      Fields h;
      h.op(0x05)
          .add("compression", text_bytes(compression))
          .add("size", u32_bytes(static_cast<std::uint32_t>(inner.size())));
      put_record(out, h, compress(inner));
      for (const auto& [conn, entries] : index) {
        Fields ih;
        ih.op(0x04).add("ver", u32_bytes(1)).add("conn", u32_bytes(conn));
        ih.add("count", u32_bytes(static_cast<std::uint32_t>(entries.size())));
        Bytes data;
        for (const auto& [t, offset] : entries) {
          const Bytes tb = time_bytes(t);
          data.insert(data.end(), tb.begin(), tb.end());
          put_u32(data, offset);
        }
        put_record(out, ih, data);
      }
      infos.push_back(info);
    }
    if (!write_index) return out;
    const std::uint64_t index_pos = out.size();
    for (const BagConnection& c : connections) {
      const Bytes r = connection_record(c);
      out.insert(out.end(), r.begin(), r.end());
    }
    for (const Info& info : infos) {
      Fields h;
      h.op(0x06).add("ver", u32_bytes(1)).add("chunk_pos", u64_bytes(info.pos));
      h.add("start_time", time_bytes(info.start)).add("end_time", time_bytes(info.end));
      h.add("count", u32_bytes(static_cast<std::uint32_t>(info.counts.size())));
      Bytes data;
      for (const auto& [conn, n] : info.counts) put_u32(data, conn), put_u32(data, n);
      put_record(out, h, data);
    }
    header = bag_header(index_pos);
    std::copy(header.begin(), header.end(), out.begin() + static_cast<std::ptrdiff_t>(header_at));
    return out;
  }
};

inline void write_file(const std::filesystem::path& path, const Bytes& bytes) {
  std::ofstream f(path, std::ios::binary);
  f.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
}

/// A message payload, field by field: ROS 1 (packed little-endian) or CDR (aligned from the byte
/// after the 4-byte encapsulation header, either byte order).
struct PayloadWriter {
  bool cdr = false, big_endian = false;
  Bytes bytes;

  static PayloadWriter ros1() { return {}; }
  static PayloadWriter cdr_le() { return {true, false, {0x00, 0x01, 0x00, 0x00}}; }
  static PayloadWriter cdr_be() { return {true, true, {0x00, 0x00, 0x00, 0x00}}; }

  PayloadWriter& align(std::size_t n) {
    if (cdr)
      while ((bytes.size() - 4) % n != 0) bytes.push_back(0);
    return *this;
  }
  template <class T>
  PayloadWriter& put(T v) {
    align(sizeof v);
    std::uint8_t b[sizeof v];
    std::memcpy(b, &v, sizeof v);
    if (big_endian)
      for (std::size_t i = sizeof v; i-- > 0;) bytes.push_back(b[i]);
    else
      bytes.insert(bytes.end(), b, b + sizeof v);
    return *this;
  }
  PayloadWriter& u8(std::uint8_t v) { return put(v); }
  PayloadWriter& u16(std::uint16_t v) { return put(v); }
  PayloadWriter& u32(std::uint32_t v) { return put(v); }
  PayloadWriter& i32(std::int32_t v) { return put(v); }
  PayloadWriter& u64(std::uint64_t v) { return put(v); }
  PayloadWriter& f32(float v) { return put(v); }
  PayloadWriter& f64(double v) { return put(v); }
  PayloadWriter& string(const std::string& s) {
    u32(static_cast<std::uint32_t>(s.size() + (cdr ? 1 : 0)));
    bytes.insert(bytes.end(), s.begin(), s.end());
    if (cdr) bytes.push_back(0);
    return *this;
  }
  PayloadWriter& time(std::uint32_t sec, std::uint32_t nsec) { return u32(sec).u32(nsec); }
  /// std_msgs/Header: ROS 1 has a seq first.
  PayloadWriter& header(std::uint32_t sec, std::uint32_t nsec, const std::string& frame) {
    if (!cdr) u32(7);
    return time(sec, nsec).string(frame);
  }
};

}  // namespace evalt::test
