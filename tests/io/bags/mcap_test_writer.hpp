#pragma once
// A test-only MCAP writer, from the specification: records as bytes, and a file assembled from
// them with an optional summary (Schemas, Channels, Statistics, ChunkIndexes) whose offsets it
// works out. Independent of the reader: it shares no code with src/io/bags.

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include <lz4frame.h>
#include <zstd.h>

namespace evalt::test_mcap {

using Bytes = std::vector<std::uint8_t>;

inline void put(Bytes& b, std::uint64_t v, int n) {
  for (int i = 0; i < n; ++i) b.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
}
inline void put_string(Bytes& b, const std::string& s) {
  put(b, s.size(), 4);
  b.insert(b.end(), s.begin(), s.end());
}
inline Bytes record(std::uint8_t opcode, const Bytes& content) {
  Bytes r{opcode};
  put(r, content.size(), 8);
  r.insert(r.end(), content.begin(), content.end());
  return r;
}
inline Bytes schema(std::uint16_t id, const std::string& name, const std::string& text) {
  Bytes c;
  put(c, id, 2);
  put_string(c, name);
  put_string(c, "ros2msg");
  put_string(c, text);  // data: u32 length + bytes, like a string
  return record(0x03, c);
}
inline Bytes channel(std::uint16_t id, std::uint16_t schema_id, const std::string& topic,
                     const std::string& encoding = "cdr") {
  Bytes c;
  put(c, id, 2);
  put(c, schema_id, 2);
  put_string(c, topic);
  put_string(c, encoding);
  put(c, 0, 4);  // metadata: an empty map
  return record(0x04, c);
}
inline Bytes message(std::uint16_t channel_id, std::uint32_t sequence, std::uint64_t log_time, const Bytes& data) {
  Bytes c;
  put(c, channel_id, 2);
  put(c, sequence, 4);
  put(c, log_time, 8);
  put(c, log_time + 1, 8);  // publish_time
  c.insert(c.end(), data.begin(), data.end());
  return record(0x05, c);
}

inline std::uint32_t crc32(const Bytes& b) {
  std::uint32_t crc = 0xFFFFFFFFu;
  for (const std::uint8_t x : b) {
    crc ^= x;
    for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
  }
  return ~crc;
}

/// A Chunk record of `records` (concatenated records), compressed with "", "zstd" or "lz4".
inline Bytes chunk(const Bytes& records, const std::string& compression, bool with_crc = true) {
  Bytes packed = records;
  if (compression == "zstd") {
    packed.resize(ZSTD_compressBound(records.size()));
    packed.resize(ZSTD_compress(packed.data(), packed.size(), records.data(), records.size(), 3));
  } else if (compression == "lz4") {
    packed.resize(LZ4F_compressFrameBound(records.size(), nullptr));
    packed.resize(LZ4F_compressFrame(packed.data(), packed.size(), records.data(), records.size(), nullptr));
  }
  Bytes c;
  put(c, 0, 8);  // message_start_time (not read)
  put(c, 0, 8);  // message_end_time
  put(c, records.size(), 8);
  put(c, with_crc ? crc32(records) : 0, 4);
  put_string(c, compression);
  put(c, packed.size(), 8);
  c.insert(c.end(), packed.begin(), packed.end());
  return record(0x06, c);
}

/// A file being assembled: the data section's records, then `finish`.
struct FileBuilder {
  Bytes bytes{0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};
  Bytes summary;  // Schema and Channel copies, added by the caller
  std::map<std::uint16_t, std::uint64_t> counts;
  std::uint64_t messages = 0;
  std::uint32_t chunk_count = 0;
  Bytes chunk_indexes;

  FileBuilder() {
    Bytes h;
    put_string(h, "ros2");
    put_string(h, "evalt test");
    append(record(0x01, h));
  }
  void append(const Bytes& r) { bytes.insert(bytes.end(), r.begin(), r.end()); }
  /// A chunk, and its ChunkIndex naming `channels`.
  void append_chunk(const Bytes& chunk_record, const std::vector<std::uint16_t>& channels,
                    const std::string& compression) {
    Bytes c;
    put(c, 0, 8);
    put(c, 0, 8);
    put(c, bytes.size(), 8);          // chunk_start_offset
    put(c, chunk_record.size(), 8);   // chunk_length
    put(c, channels.size() * 10, 4);  // message_index_offsets: channel u16 -> offset u64
    for (const std::uint16_t ch : channels) {
      put(c, ch, 2);
      put(c, 0, 8);
    }
    put(c, 0, 8);  // message_index_length
    put_string(c, compression);
    put(c, 0, 8);  // compressed_size
    put(c, 0, 8);  // uncompressed_size
    const Bytes r = record(0x08, c);
    chunk_indexes.insert(chunk_indexes.end(), r.begin(), r.end());
    ++chunk_count;
    append(chunk_record);
  }
  /// DataEnd, the summary (when `with_summary`), the Footer and the magic.
  Bytes finish(bool with_summary, std::uint64_t first = 0, std::uint64_t last = 0) {
    append(record(0x0F, Bytes{0, 0, 0, 0}));  // DataEnd, data_section_crc 0: not computed
    std::uint64_t summary_start = 0;
    if (with_summary) {
      summary_start = bytes.size();
      append(summary);
      Bytes s;
      put(s, messages, 8);
      put(s, 0, 2);  // schema_count
      put(s, counts.size(), 4);
      put(s, 0, 4);  // attachment_count
      put(s, 0, 4);  // metadata_count
      put(s, chunk_count, 4);
      put(s, first, 8);
      put(s, last, 8);
      put(s, counts.size() * 10, 4);  // channel_message_counts: u16 -> u64
      for (const auto& [ch, n] : counts) {
        put(s, ch, 2);
        put(s, n, 8);
      }
      append(record(0x0B, s));
      append(chunk_indexes);
    }
    Bytes f;
    put(f, summary_start, 8);
    put(f, 0, 8);  // summary_offset_start: none
    put(f, 0, 4);  // summary_crc: not computed
    append(record(0x02, f));
    bytes.insert(bytes.end(), {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'});
    return bytes;
  }
};

inline std::filesystem::path write_file(const std::filesystem::path& path, const Bytes& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  return path;
}

}  // namespace evalt::test_mcap
