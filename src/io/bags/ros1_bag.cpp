#include "evalt/io/bags/ros1_bag.hpp"

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <map>
#include <set>
#include <tuple>
#include <unordered_map>

#include "evalt/core/error.hpp"
#include "io/bags/chunk_decompression.hpp"
#include "io/bags/ros1_records.hpp"
#include "io/binary_file.hpp"

namespace evalt {
namespace {

constexpr std::string_view magic = "#ROSBAG V2.0\n";
// Every header a bag writer emits is a few fields; a connection's definition is in its data.
constexpr std::uint32_t max_record_header = 1u << 20;

std::string op_name(std::uint8_t op) {
  switch (static_cast<ros1::Op>(op)) {
    case ros1::Op::message_data:
      return "message data";
    case ros1::Op::bag_header:
      return "bag header";
    case ros1::Op::index_data:
      return "index data";
    case ros1::Op::chunk:
      return "chunk";
    case ros1::Op::chunk_info:
      return "chunk info";
    case ros1::Op::connection:
      return "connection";
  }
  return "unknown op " + std::to_string(op);
}

}  // namespace

struct Ros1Bag::State {
  struct Chunk {
    std::int64_t pos = 0;                          // of the chunk record
    std::size_t counts_begin = 0, counts_end = 0;  // into `counts`
  };
  struct FileRecord {
    std::int64_t pos = 0, data_pos = 0;
    std::uint32_t header_size = 0, data_size = 0;
  };

  std::string name;
  Config config;
  std::FILE* file = nullptr;
  std::int64_t size = 0;

  std::vector<BagTopic> topics;
  std::unordered_map<std::uint32_t, std::size_t> topic_of_connection;
  std::map<std::tuple<std::string, std::string, std::string>, std::size_t> topic_by_key;
  std::vector<Chunk> chunks;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> counts;  // (connection, messages) per chunk
  std::set<std::string> compressions;
  bool indexed = false;
  std::string salvage_problem;

  // Reading.
  std::vector<bool> selected;
  std::size_t next_chunk = 0;
  bool in_chunk = false;
  std::int64_t chunk_pos = 0, chunk_data_pos = 0;
  bool chunk_compressed = false;
  std::span<const std::uint8_t> chunk;
  std::size_t chunk_cursor = 0;
  std::vector<std::uint8_t> header_buffer, data_buffer, decompressed;
  ros1::RecordFields fields, connection_fields;
  ros1::ChunkDecompressor decompressor;

  ~State() {
    if (file != nullptr) std::fclose(file);
  }

  [[noreturn]] void fail(std::int64_t offset, const std::string& message) const {
    throw InputError(name, InputError::Unit::byte, offset, message);
  }

  void read_at(std::int64_t pos, void* dst, std::size_t n) {
    if (n == 0) return;
    if (fseeko(file, static_cast<off_t>(pos), SEEK_SET) != 0 || std::fread(dst, 1, n, file) != n)
      fail(pos, "cannot read " + std::to_string(n) + " bytes: " + std::strerror(errno));
  }

  // The record at `pos`, which must end by `end`: its header read into `header_buffer` and
  // parsed into `fields`. False, with `cut` saying why, when the file ends inside it.
  bool read_record(std::int64_t pos, std::int64_t end, FileRecord& r, std::string& cut) {
    r.pos = pos;
    std::uint8_t word[4];
    if (end - pos < 4) {
      cut = "record header length cut (" + std::to_string(end - pos) + " bytes left)";
      return false;
    }
    read_at(pos, word, 4);
    r.header_size = ros1::load_u32(word);
    if (r.header_size > max_record_header)
      fail(pos, "record header of " + std::to_string(r.header_size) + " bytes is over the " +
                    std::to_string(max_record_header) + " a bag record header may hold: not a bag record");
    if (std::int64_t{r.header_size} + 8 > end - pos) {
      cut = "record header of " + std::to_string(r.header_size) + " bytes runs past the end (" +
            std::to_string(end - pos - 4) + " bytes left)";
      return false;
    }
    header_buffer.resize(r.header_size);
    read_at(pos + 4, header_buffer.data(), r.header_size);
    read_at(pos + 4 + r.header_size, word, 4);
    r.data_size = ros1::load_u32(word);
    r.data_pos = pos + 8 + r.header_size;
    if (std::int64_t{r.data_size} > end - r.data_pos) {
      cut = "record data of " + std::to_string(r.data_size) + " bytes runs past the end (" +
            std::to_string(end - r.data_pos) + " bytes left)";
      return false;
    }
    fields.parse(header_buffer, name, pos);
    return true;
  }

  void read_data(const FileRecord& r) {
    if (r.data_size > config.max_chunk_bytes)
      fail(r.pos, "record data of " + std::to_string(r.data_size) + " bytes is over the " +
                      std::to_string(config.max_chunk_bytes) + " bytes accepted for one chunk");
    data_buffer.resize(r.data_size);
    read_at(r.data_pos, data_buffer.data(), r.data_size);
  }

  // A connection record: its header (in `header_fields`) names the id, its data the topic.
  void add_connection(const ros1::RecordFields& header_fields, std::span<const std::uint8_t> data,
                      std::int64_t offset) {
    const std::uint32_t id = header_fields.u32("conn");
    connection_fields.parse(data, name, offset);
    BagTopic topic;
    topic.name = std::string(connection_fields.text("topic"));
    topic.type = std::string(connection_fields.text("type"));
    topic.md5sum = std::string(connection_fields.text("md5sum"));
    const auto definition = connection_fields.find("message_definition");
    topic.definition.assign(reinterpret_cast<const char*>(definition.data()), definition.size());
    if (auto known = topic_of_connection.find(id); known != topic_of_connection.end()) {
      const BagTopic& t = topics[known->second];
      if (t.name != topic.name || t.type != topic.type || t.md5sum != topic.md5sum)
        fail(offset, "connection " + std::to_string(id) + " is declared again as another topic or type");
      return;
    }
    const auto key = std::make_tuple(topic.name, topic.type, topic.md5sum);
    auto [it, fresh] = topic_by_key.emplace(key, topics.size());
    if (fresh) {
      topic.messages = 0;
      topics.push_back(std::move(topic));
    }
    topic_of_connection.emplace(id, it->second);
  }

  // Reads and decompresses the chunk record at `pos` (its header already in `fields`).
  void load_chunk(const FileRecord& r) {
    const std::string compression(fields.text("compression"));
    const std::uint32_t unpacked = fields.u32("size");
    read_data(r);
    chunk_pos = r.pos;
    chunk_data_pos = r.data_pos;
    chunk_compressed = compression != "none";
    compressions.insert(compression);
    if (!chunk_compressed) {
      if (unpacked != r.data_size)
        fail(r.pos, "uncompressed chunk of " + std::to_string(r.data_size) + " bytes declares size " +
                        std::to_string(unpacked));
      chunk = data_buffer;
    } else {
      if (unpacked > config.max_chunk_bytes)
        fail(r.pos, "chunk decompresses to " + std::to_string(unpacked) + " bytes, over the " +
                        std::to_string(config.max_chunk_bytes) + " accepted");
      const std::string problem = decompressor.decompress(compression, data_buffer, unpacked, decompressed);
      if (!problem.empty()) fail(r.pos, problem);
      chunk = decompressed;
    }
    chunk_cursor = 0;
  }

  std::int64_t offset_in_chunk(std::size_t at) const {
    return chunk_compressed ? chunk_pos : chunk_data_pos + static_cast<std::int64_t>(at);
  }

  // The next record of the loaded chunk into `fields`; false at its end.
  bool next_in_chunk(ros1::RecordSpan& record, std::int64_t& offset) {
    if (chunk_cursor >= chunk.size()) return false;
    std::string cut;
    offset = offset_in_chunk(chunk_cursor);
    if (!ros1::split_record(chunk, chunk_cursor, record, cut))
      fail(offset, "inside the chunk at byte " + std::to_string(chunk_pos) + ": " + cut);
    fields.parse(record.header, name, offset);
    chunk_cursor += record.size;
    return true;
  }

  void open(const std::filesystem::path& path) {
    file = io_detail::open_seekable(path, name, size);
    std::uint8_t head[13] = {};
    const auto got = static_cast<std::int64_t>(std::min<std::int64_t>(size, 13));
    read_at(0, head, static_cast<std::size_t>(got));
    if (got < 13 || std::memcmp(head, magic.data(), magic.size()) != 0) {
      if (got >= 9 && std::memcmp(head, "#ROSBAG V", 9) == 0)
        fail(0, "ROS bag version '" +
                    std::string(reinterpret_cast<const char*>(head) + 9, static_cast<std::size_t>(got) - 9) +
                    "' is not 2.0, the only one read");
      fail(0, "not a ROS 1 bag: it does not start with '#ROSBAG V2.0'");
    }
    FileRecord header;
    std::string cut;
    if (!read_record(13, size, header, cut)) fail(13, "truncated bag header: " + cut);
    if (fields.op() != static_cast<std::uint8_t>(ros1::Op::bag_header))
      fail(13, "first record is a " + op_name(fields.op()) + " record, not the bag header");
    const std::uint64_t index_pos = fields.u64("index_pos");
    const std::uint32_t conn_count = fields.u32("conn_count");
    const std::uint32_t chunk_count = fields.u32("chunk_count");
    const std::int64_t first = header.data_pos + header.data_size;
    if (index_pos != 0 && index_pos < static_cast<std::uint64_t>(first))
      fail(13, "bag header's index_pos " + std::to_string(index_pos) + " points inside the header");
    if (index_pos != 0 && index_pos < static_cast<std::uint64_t>(size)) {
      try {
        read_index(static_cast<std::int64_t>(index_pos), first, conn_count, chunk_count);
        indexed = true;
        return;
      } catch (const InputError& e) {
        if (!config.salvage) throw;
        salvage_problem = std::string(e.what()) + " (the index was rebuilt by a scan)";
        reset_index();
      }
    }
    const bool closed = index_pos != 0;  // a bag header rewritten at closing counts its chunks
    scan(first, closed && index_pos < static_cast<std::uint64_t>(size) ? static_cast<std::int64_t>(index_pos) : size);
    if (closed && chunks.size() < chunk_count && salvage_problem.empty()) {
      const std::string problem = "truncated bag: its header declares " + std::to_string(chunk_count) + " chunks, " +
                                  std::to_string(chunks.size()) + " are whole";
      if (!config.salvage) fail(size, problem + " (salvage reads them)");
      salvage_problem = name + ": byte " + std::to_string(size) + ": " + problem;
    }
  }

  void reset_index() {
    topics.clear();
    topic_of_connection.clear();
    topic_by_key.clear();
    chunks.clear();
    counts.clear();
  }

  void read_index(std::int64_t index_pos, std::int64_t first, std::uint32_t conn_count, std::uint32_t chunk_count) {
    std::int64_t pos = index_pos;
    std::uint32_t connections = 0;
    while (pos < size) {
      FileRecord r;
      std::string cut;
      if (!read_record(pos, size, r, cut)) fail(pos, "truncated index: " + cut);
      const std::uint8_t op = fields.op();
      if (op == static_cast<std::uint8_t>(ros1::Op::connection)) {
        read_data(r);
        add_connection(fields, data_buffer, pos);
        ++connections;
      } else if (op == static_cast<std::uint8_t>(ros1::Op::chunk_info)) {
        if (fields.u32("ver") != 1) fail(pos, "chunk info version " + std::to_string(fields.u32("ver")) + " is not 1");
        const std::uint64_t chunk_pos = fields.u64("chunk_pos");
        const std::uint32_t n = fields.u32("count");
        if (chunk_pos < static_cast<std::uint64_t>(first) || chunk_pos >= static_cast<std::uint64_t>(index_pos))
          fail(pos, "chunk info points at byte " + std::to_string(chunk_pos) + ", outside the chunks");
        if (std::uint64_t{n} * 8 != r.data_size)
          fail(pos,
               "chunk info of " + std::to_string(n) + " connections holds " + std::to_string(r.data_size) + " bytes");
        read_data(r);
        Chunk c{static_cast<std::int64_t>(chunk_pos), counts.size(), counts.size() + n};
        for (std::uint32_t i = 0; i < n; ++i)
          counts.emplace_back(ros1::load_u32(data_buffer.data() + 8 * i),
                              ros1::load_u32(data_buffer.data() + 8 * i + 4));
        if (!chunks.empty() && c.pos <= chunks.back().pos) fail(pos, "chunk infos are not in file order");
        chunks.push_back(c);
      } else {
        fail(pos, "a " + op_name(op) + " record in the index, which holds connections and chunk infos only");
      }
      pos = r.data_pos + r.data_size;
    }
    if (connections != conn_count)
      fail(index_pos, "index holds " + std::to_string(connections) + " connections, the bag header declares " +
                          std::to_string(conn_count));
    if (chunks.size() != chunk_count)
      fail(index_pos, "index holds " + std::to_string(chunks.size()) + " chunk infos, the bag header declares " +
                          std::to_string(chunk_count));
    // Each chunk info must point at a chunk; its header names the compression.
    for (const Chunk& c : chunks) {
      FileRecord r;
      std::string cut;
      if (!read_record(c.pos, index_pos, r, cut)) fail(c.pos, "the chunk a chunk info points at is cut: " + cut);
      if (fields.op() != static_cast<std::uint8_t>(ros1::Op::chunk))
        fail(c.pos, "a chunk info points at a " + op_name(fields.op()) + " record, not a chunk");
      compressions.insert(std::string(fields.text("compression")));
    }
    for (const auto& [connection, n] : counts) {
      const auto it = topic_of_connection.find(connection);
      if (it == topic_of_connection.end())
        fail(index_pos,
             "a chunk info counts messages of connection " + std::to_string(connection) + ", which no record declares");
      topics[it->second].messages += n;
    }
  }

  // Rebuilds the index from the chunks: every whole chunk is read once.
  void scan(std::int64_t first, std::int64_t end) {
    std::int64_t pos = first;
    std::unordered_map<std::uint32_t, std::uint32_t> in_chunk_counts;
    while (pos < end) {
      FileRecord r;
      std::string cut;
      try {
        if (!read_record(pos, end, r, cut))
          fail(pos, "truncated bag: " + cut + (config.salvage ? "" : " (salvage reads the whole chunks before it)"));
        const std::uint8_t op = fields.op();
        if (op == static_cast<std::uint8_t>(ros1::Op::chunk)) {
          load_chunk(r);
          in_chunk_counts.clear();
          ros1::RecordSpan record;
          std::int64_t offset = 0;
          while (next_in_chunk(record, offset)) {
            const std::uint8_t inner = fields.op();
            if (inner == static_cast<std::uint8_t>(ros1::Op::connection)) {
              add_connection(fields, record.data, offset);
            } else if (inner == static_cast<std::uint8_t>(ros1::Op::message_data)) {
              const std::uint32_t connection = fields.u32("conn");
              if (!topic_of_connection.contains(connection))
                fail(offset,
                     "message of connection " + std::to_string(connection) + ", which no record declares before it");
              ++in_chunk_counts[connection];
            } else {
              fail(offset, "a " + op_name(inner) + " record inside a chunk");
            }
          }
          Chunk c{r.pos, counts.size(), counts.size() + in_chunk_counts.size()};
          for (const auto& [connection, n] : in_chunk_counts) {
            counts.emplace_back(connection, n);
            topics[topic_of_connection.at(connection)].messages += n;
          }
          chunks.push_back(c);
        } else if (op == static_cast<std::uint8_t>(ros1::Op::connection)) {
          read_data(r);
          add_connection(fields, data_buffer, pos);
        } else if (op == static_cast<std::uint8_t>(ros1::Op::message_data)) {
          // Recorders write a chunk's header with sizes 0 and fill them in when the chunk is
          // done: loose messages are a chunk that was never finished.
          fail(pos,
               "a message data record outside any chunk: the chunk before it was never finished (a recording cut off)" +
                   std::string(config.salvage ? "" : "; salvage reads the whole chunks before it"));
        } else if (op != static_cast<std::uint8_t>(ros1::Op::index_data) &&
                   op != static_cast<std::uint8_t>(ros1::Op::chunk_info)) {
          fail(pos, "a " + op_name(op) + " record among the chunks");
        }
      } catch (const InputError& e) {
        if (!config.salvage) throw;
        salvage_problem = e.what();
        return;
      }
      pos = r.data_pos + r.data_size;
    }
  }

  bool chunk_selected(const Chunk& c) const {
    for (std::size_t i = c.counts_begin; i < c.counts_end; ++i) {
      const auto it = topic_of_connection.find(counts[i].first);
      if (it != topic_of_connection.end() && selected[it->second] && counts[i].second > 0) return true;
    }
    return false;
  }

  bool next(BagMessage& message) {
    for (;;) {
      if (!in_chunk) {
        while (next_chunk < chunks.size() && !chunk_selected(chunks[next_chunk])) ++next_chunk;
        if (next_chunk >= chunks.size()) return false;
        const Chunk& c = chunks[next_chunk++];
        FileRecord r;
        std::string cut;
        try {
          if (!read_record(c.pos, size, r, cut)) fail(c.pos, "truncated chunk: " + cut);
          if (fields.op() != static_cast<std::uint8_t>(ros1::Op::chunk))
            fail(c.pos, "the index points at a " + op_name(fields.op()) + " record, not a chunk");
          load_chunk(r);
        } catch (const InputError& e) {
          if (!config.salvage) throw;
          if (salvage_problem.empty()) salvage_problem = e.what();
          continue;
        }
        in_chunk = true;
      }
      ros1::RecordSpan record;
      std::int64_t offset = 0;
      while (next_in_chunk(record, offset)) {
        const std::uint8_t op = fields.op();
        if (op == static_cast<std::uint8_t>(ros1::Op::connection)) continue;
        if (op != static_cast<std::uint8_t>(ros1::Op::message_data))
          fail(offset, "a " + op_name(op) + " record inside a chunk");
        const std::uint32_t connection = fields.u32("conn");
        const auto it = topic_of_connection.find(connection);
        if (it == topic_of_connection.end())
          fail(offset, "message of connection " + std::to_string(connection) + ", which no record declares");
        if (!selected[it->second]) continue;
        message.topic = it->second;
        message.record_time_ns = fields.time_ns("time");
        message.payload = record.data;
        message.offset = offset;
        return true;
      }
      in_chunk = false;
    }
  }
};

Ros1Bag::Ros1Bag(const std::filesystem::path& path, Config config) : state_(std::make_unique<State>()) {
  state_->name = path.string();
  state_->config = config;
  state_->open(path);
  state_->selected.assign(state_->topics.size(), false);
}

Ros1Bag::~Ros1Bag() = default;
Ros1Bag::Ros1Bag(Ros1Bag&&) noexcept = default;
Ros1Bag& Ros1Bag::operator=(Ros1Bag&&) noexcept = default;

std::string Ros1Bag::compression() const {
  std::string all;
  for (const std::string& c : state_->compressions) all += (all.empty() ? "" : ",") + c;
  return all.empty() ? "none" : all;
}

const std::vector<BagTopic>& Ros1Bag::topics() const noexcept { return state_->topics; }
bool Ros1Bag::indexed() const noexcept { return state_->indexed; }
std::size_t Ros1Bag::chunk_count() const noexcept { return state_->chunks.size(); }
std::string Ros1Bag::salvage_summary() const { return state_->salvage_problem; }

void Ros1Bag::select(std::span<const std::size_t> topics) {
  State& s = *state_;
  s.selected.assign(s.topics.size(), false);
  for (const std::size_t t : topics) {
    if (t >= s.topics.size())
      throw ConfigError("topic index " + std::to_string(t) + " is not one of the bag's " +
                        std::to_string(s.topics.size()));
    s.selected[t] = true;
  }
  s.next_chunk = 0;
  s.in_chunk = false;
}

bool Ros1Bag::next(BagMessage& message) { return state_->next(message); }

bool Ros1Bag::recognises(std::span<const std::uint8_t> head) noexcept {
  return head.size() >= magic.size() && std::memcmp(head.data(), magic.data(), magic.size()) == 0;
}

}  // namespace evalt
