#include "evalt/io/bags/mcap.hpp"

#include <algorithm>
#include <cstring>

#include "evalt/core/error.hpp"
#include "io/bags/mcap_records.hpp"
#include "io/binary_file.hpp"

namespace evalt {

using namespace mcap_detail;

namespace {

constexpr std::int64_t header_at = 8;
/// A Message's fixed fields: channel_id u16, sequence u32, log_time u64, publish_time u64.
constexpr std::size_t message_fields = 22;
/// A Chunk's fields before its compression string: message_start_time, message_end_time,
/// uncompressed_size (u64 each), uncompressed_crc (u32), the string's length (u32).
constexpr std::size_t chunk_fields = 32;

}  // namespace

McapFile::McapFile(const std::filesystem::path& path, Config config) : name_(path.string()), config_(config) {
  if (config_.max_chunk_bytes <= 0 || config_.max_record_bytes <= 0) {
    throw ConfigError("McapFile: max_chunk_bytes and max_record_bytes must be positive");
  }
  file_ = io_detail::open_seekable(path, name_, size_);
  try {
    std::uint8_t head[8 + record_prefix];
    const std::size_t got = static_cast<std::size_t>(std::min<std::int64_t>(size_, sizeof head));
    if (!read_at(0, head, got) || got < sizeof magic || std::memcmp(head, magic, sizeof magic) != 0) {
      fail(0, "not an MCAP file: it does not start with the magic \\x89MCAP0\\r\\n");
    }
    if (got < sizeof head) {
      fail(static_cast<std::int64_t>(got), "truncated file: it ends inside the Header record's opcode and length");
    }
    const std::uint64_t length = load_u64(head + 9);
    if (head[8] != Opcode::header) fail(header_at, "the first record is not a Header");
    if (length > static_cast<std::uint64_t>(std::min(config_.max_record_bytes, size_ - 17))) {
      fail(header_at, "the Header's length " + std::to_string(length) + " runs past the end of the file");
    }
    record_.resize(length);
    if (!read_at(17, record_.data(), record_.size())) fail(17, "cannot read the Header");
    FieldReader header(record_, 17, name_);
    profile_ = std::string(header.string());
    (void)header.string();  // library
    data_start_ = 17 + static_cast<std::int64_t>(length);
    read_footer_and_summary();
    order_topics_by_channel();
  } catch (...) {
    std::fclose(file_);
    throw;
  }
  std::vector<std::size_t> all(topics_.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = i;
  select(all);
}

McapFile::~McapFile() {
  if (file_ != nullptr) std::fclose(file_);
}

void McapFile::fail(std::int64_t offset, const std::string& message) const {
  throw InputError(name_, InputError::Unit::byte, offset, message);
}

bool McapFile::read_at(std::int64_t offset, void* out, std::size_t size) {
  if (offset != file_at_ && fseeko(file_, offset, SEEK_SET) != 0) {
    file_at_ = -1;
    return false;
  }
  const std::size_t got = std::fread(out, 1, size, file_);
  file_at_ = offset + static_cast<std::int64_t>(got);
  return got == size;
}

void McapFile::read_footer_and_summary() {
  // A recording cut off before its end has no trailing magic: then every whole record counts.
  constexpr std::int64_t tail = record_prefix + footer_content + 8;
  std::uint8_t end[tail];
  cut_ = true;
  if (size_ >= data_start_ + tail && read_at(size_ - tail, end, sizeof end) &&
      std::memcmp(end + tail - 8, magic, sizeof magic) == 0) {
    cut_ = false;
  }
  if (cut_) {
    data_end_ = size_;
    scan();
    return;
  }
  const std::int64_t footer_at = size_ - tail;
  if (end[0] != Opcode::footer || load_u64(end + 1) != static_cast<std::uint64_t>(footer_content)) {
    fail(footer_at, "the file ends in the MCAP magic but no Footer record precedes it");
  }
  FieldReader footer({end + record_prefix, footer_content}, footer_at + record_prefix, name_);
  const std::int64_t summary_start = footer.i64("summary_start");
  const std::int64_t offsets_start = footer.i64("summary_offset_start");
  const std::uint32_t summary_crc = footer.u32();
  if (summary_start != 0 && (summary_start < data_start_ || summary_start > footer_at)) {
    fail(footer_at + record_prefix,
         "the Footer's summary start " + std::to_string(summary_start) + " is outside the file's records");
  }
  if (offsets_start != 0 && (offsets_start < std::max(summary_start, data_start_) || offsets_start > footer_at)) {
    fail(footer_at + record_prefix + 8,
         "the Footer's summary offset start " + std::to_string(offsets_start) + " is outside the file's records");
  }
  data_end_ = summary_start != 0 ? summary_start : (offsets_start != 0 ? offsets_start : footer_at);
  if (summary_start != 0) {
    const std::int64_t summary_end = offsets_start != 0 ? offsets_start : footer_at;
    // The CRC covers the summary, the summary offsets and the Footer up to its CRC field.
    const std::int64_t crc_end = footer_at + record_prefix + 16;
    if (crc_end - summary_start > config_.max_record_bytes) {
      fail(summary_start, "the summary section's " + std::to_string(crc_end - summary_start) +
                              " bytes are over the bound of " + std::to_string(config_.max_record_bytes));
    }
    record_.resize(static_cast<std::size_t>(crc_end - summary_start));
    if (!read_at(summary_start, record_.data(), record_.size())) fail(summary_start, "cannot read the summary");
    if (summary_crc != 0 && crc32(record_) != summary_crc) {
      fail(footer_at + record_prefix + 16, "the summary's CRC does not match its bytes");
    }
    parse_summary({record_.data(), static_cast<std::size_t>(summary_end - summary_start)}, summary_start);
  }
  if (!indexed_) scan();
}

void McapFile::order_topics_by_channel() {
  // A file without a summary declares its channels as they are first used; by id, the topics
  // come out alike whether the summary or a scan found them.
  std::vector<BagTopic> ordered;
  ordered.reserve(topics_.size());
  for (std::int32_t& topic : topic_by_channel_) {
    if (topic < 0) continue;
    ordered.push_back(std::move(topics_[static_cast<std::size_t>(topic)]));
    topic = static_cast<std::int32_t>(ordered.size() - 1);
  }
  topics_ = std::move(ordered);
}

void McapFile::parse_summary(std::span<const std::uint8_t> summary, std::int64_t base) {
  std::vector<std::pair<std::uint16_t, std::int64_t>> counts;
  bool statistics = false;
  std::size_t at = 0;
  while (at < summary.size()) {
    const std::int64_t record = base + static_cast<std::int64_t>(at);
    if (summary.size() - at < record_prefix) fail(record, "the summary section ends inside a record");
    const std::uint8_t opcode = summary[at];
    const std::uint64_t length = load_u64(summary.data() + at + 1);
    if (length > summary.size() - at - record_prefix) fail(record, "a record runs past the summary section");
    FieldReader fields(summary.subspan(at + record_prefix, length), record + record_prefix, name_);
    at += record_prefix + length;
    if (opcode == Opcode::schema) {
      add_schema(fields);
    } else if (opcode == Opcode::channel) {
      add_channel(fields);
    } else if (opcode == Opcode::statistics) {
      statistics = true;
      const std::int64_t n = fields.i64("message_count");
      (void)fields.u16();                              // schema_count
      for (int i = 0; i < 4; ++i) (void)fields.u32();  // channel, attachment, metadata, chunk counts
      start_ns_ = fields.i64("message_start_time");
      end_ns_ = fields.i64("message_end_time");
      message_count_ = n;
      FieldReader map = fields.group();
      while (!map.done()) {
        const std::uint16_t channel = map.u16();
        counts.emplace_back(channel, map.i64("a channel's message count"));
      }
    } else if (opcode == Opcode::chunk_index) {
      (void)fields.u64(), (void)fields.u64();  // message start and end times
      ChunkChannels chunk;
      chunk.offset = fields.i64("chunk_start_offset");
      (void)fields.u64();  // chunk_length
      FieldReader map = fields.group();
      while (!map.done()) {
        chunk.channels.push_back(map.u16());
        (void)map.u64();  // where the channel's MessageIndex is
      }
      // Without MessageIndexes a chunk's channels are unknown: such a chunk is always read.
      chunk.channels_known = !chunk.channels.empty();
      (void)fields.u64();  // message_index_length
      compressions_.emplace_back(fields.string());
      if (chunk.offset < data_start_ || chunk.offset >= data_end_) {
        fail(record + record_prefix + 16, "a ChunkIndex points outside the data section");
      }
      chunk_index_.push_back(std::move(chunk));
    }
  }
  std::sort(chunk_index_.begin(), chunk_index_.end(),
            [](const ChunkChannels& a, const ChunkChannels& b) { return a.offset < b.offset; });
  indexed_ = statistics && (!topics_.empty() || message_count_ == 0);
  if (!indexed_) {
    // Without Statistics (or the Channels) the counts come from a scan, which finds it all anew.
    topics_.clear();
    topic_by_channel_.clear();
    schema_names_.clear();
    schema_texts_.clear();
    message_count_ = start_ns_ = end_ns_ = 0;
    return;
  }
  for (BagTopic& topic : topics_) topic.messages = 0;
  for (const auto& [channel, n] : counts) topics_[topic_of(channel, base)].messages = n;
}

void McapFile::add_schema(FieldReader& fields) {
  const std::uint16_t id = fields.u16();
  const std::string_view name = fields.string();
  (void)fields.string();  // encoding: "ros2msg" or "ros2idl"
  const std::span<const std::uint8_t> text = fields.bytes32();
  if (id == 0) return;  // the specification reserves id 0 for "no schema"
  if (schema_names_.size() <= id) {
    schema_names_.resize(id + 1u);
    schema_texts_.resize(id + 1u);
  }
  schema_names_[id] = name.empty() ? std::string("?") : std::string(name);
  schema_texts_[id].assign(reinterpret_cast<const char*>(text.data()), text.size());
}

void McapFile::add_channel(FieldReader& fields) {
  const std::int64_t at = fields.offset();
  const std::uint16_t id = fields.u16();
  const std::uint16_t schema = fields.u16();
  const std::string_view topic = fields.string();
  const std::string_view encoding = fields.string();
  if (id < topic_by_channel_.size() && topic_by_channel_[id] >= 0) return;  // a repeat
  if (encoding != "cdr") {
    fields.fail(at, "channel " + std::to_string(id) + " (topic '" + std::string(topic) + "') has message encoding '" +
                        std::string(encoding) + "'; only ROS 2's 'cdr' is read");
  }
  if (schema != 0 && (schema >= schema_names_.size() || schema_names_[schema].empty())) {
    fields.fail(at, "channel " + std::to_string(id) + " (topic '" + std::string(topic) + "') refers to schema " +
                        std::to_string(schema) + ", which no Schema record before it declares");
  }
  if (topic_by_channel_.size() <= id) topic_by_channel_.resize(id + 1u, -1);
  topic_by_channel_[id] = static_cast<std::int32_t>(topics_.size());
  BagTopic t;
  t.name = std::string(topic);
  if (schema != 0) {
    t.type = schema_names_[schema];
    t.definition = schema_texts_[schema];
  }
  t.messages = 0;
  topics_.push_back(std::move(t));
}

std::size_t McapFile::topic_of(std::uint16_t channel, std::int64_t offset) const {
  if (channel >= topic_by_channel_.size() || topic_by_channel_[channel] < 0) {
    fail(offset, "a message on channel " + std::to_string(channel) + ", which no Channel record declares");
  }
  return static_cast<std::size_t>(topic_by_channel_[channel]);
}

void McapFile::count_message(FieldReader& fields, std::int64_t offset) {
  if (fields.remaining() < message_fields) fields.fail(fields.offset(), "a Message shorter than its fixed fields");
  const std::size_t topic = topic_of(fields.u16(), offset);
  (void)fields.u32();  // sequence
  const std::int64_t t = fields.i64("log_time");
  ++topics_[topic].messages;
  start_ns_ = message_count_ == 0 ? t : std::min(start_ns_, t);
  end_ns_ = message_count_ == 0 ? t : std::max(end_ns_, t);
  ++message_count_;
}

void McapFile::scan() {
  std::int64_t at = data_start_;
  std::uint8_t prefix[record_prefix];
  bool data_ended = false;  // a DataEnd record: what follows is the summary, cut or not
  while (data_end_ - at >= record_prefix) {
    if (!read_at(at, prefix, sizeof prefix)) fail(at, "cannot read the record");
    const std::uint64_t length = load_u64(prefix + 1);
    if (length > static_cast<std::uint64_t>(data_end_ - at - record_prefix)) {
      if (cut_) {
        const std::string cut = "truncated file: a record of " + std::to_string(length) + " bytes is cut by its end";
        if (!config_.salvage) fail(at, cut + " (salvage reads the whole records before it)");
        salvaged_ = name_ + ": byte " + std::to_string(at) + ": " + cut;
        break;  // the recording stops inside this record
      }
      fail(at, "a record of " + std::to_string(length) + " bytes runs past the data section");
    }
    const std::int64_t content = at + record_prefix;
    const std::int64_t next = content + static_cast<std::int64_t>(length);
    const std::uint8_t opcode = prefix[0];
    if (opcode == Opcode::data_end) {
      at = next;
      data_ended = true;
      break;
    }
    if (opcode == Opcode::schema || opcode == Opcode::channel || opcode == Opcode::message) {
      // Only a Message's fixed fields are needed for counting.
      std::size_t wanted = length;
      if (opcode == Opcode::message) wanted = std::min<std::size_t>(wanted, message_fields);
      if (static_cast<std::int64_t>(wanted) > config_.max_record_bytes) {
        fail(at, "a record of " + std::to_string(length) + " bytes is over the bound of " +
                     std::to_string(config_.max_record_bytes));
      }
      record_.resize(wanted);
      if (!read_at(content, record_.data(), wanted)) fail(content, "cannot read the record");
      FieldReader fields(record_, content, name_);
      if (opcode == Opcode::schema) add_schema(fields);
      if (opcode == Opcode::channel) add_channel(fields);
      if (opcode == Opcode::message) count_message(fields, at);
    } else if (opcode == Opcode::chunk) {
      load_chunk(at, length);
      std::size_t in = 0;
      while (in < chunk_size_) {
        if (chunk_size_ - in < record_prefix) fail(at, "chunk: its records end inside a record's opcode and length");
        const std::uint8_t inner = chunk_[in];
        const std::uint64_t n = load_u64(chunk_.data() + in + 1);
        if (n > chunk_size_ - in - record_prefix) {
          fail(at, "chunk: the record at uncompressed byte " + std::to_string(in) + " runs past the chunk");
        }
        FieldReader fields({chunk_.data() + in + record_prefix, n}, static_cast<std::int64_t>(in + record_prefix),
                           name_, at);
        if (inner == Opcode::schema) add_schema(fields);
        if (inner == Opcode::channel) add_channel(fields);
        if (inner == Opcode::message) count_message(fields, at);
        in += record_prefix + n;
      }
      chunk_offset_ = -1;
    }
    at = next;
  }
  // Fewer bytes than a record's opcode and length are left: the end cut the next one.
  if (cut_ && !data_ended && salvaged_.empty() && at < data_end_) {
    const std::string cut = "truncated file: " + std::to_string(data_end_ - at) + " bytes of a record's opcode and length";
    if (!config_.salvage) fail(at, cut + " (salvage reads the whole records before it)");
    salvaged_ = name_ + ": byte " + std::to_string(at) + ": " + cut;
  }
  if (cut_) data_end_ = at;
  std::sort(compressions_.begin(), compressions_.end());
  compressions_.erase(std::unique(compressions_.begin(), compressions_.end()), compressions_.end());
}

void McapFile::load_chunk(std::int64_t record, std::uint64_t length) {
  const std::int64_t content = record + record_prefix;
  std::uint8_t fields_bytes[chunk_fields];
  if (length < chunk_fields + 8) fail(content, "a Chunk shorter than its fixed fields");
  if (!read_at(content, fields_bytes, chunk_fields)) fail(content, "cannot read the Chunk");
  const std::uint64_t uncompressed = load_u64(fields_bytes + 16);
  const std::uint32_t crc = load_u32(fields_bytes + 24);
  const std::uint32_t name_length = load_u32(fields_bytes + 28);
  if (name_length > length - chunk_fields - 8 || name_length > 64) {
    fail(content + 28, "a Chunk's compression name of " + std::to_string(name_length) + " bytes");
  }
  char name_bytes[64 + 8];
  if (!read_at(content + static_cast<std::int64_t>(chunk_fields), name_bytes, name_length + 8u)) {
    fail(content, "cannot read the Chunk");
  }
  const std::string_view compression(name_bytes, name_length);
  const std::uint64_t compressed = load_u64(reinterpret_cast<const std::uint8_t*>(name_bytes) + name_length);
  const std::int64_t records = content + static_cast<std::int64_t>(chunk_fields + name_length + 8);
  if (compressed > length - chunk_fields - name_length - 8) {
    fail(records - 8, "a Chunk's " + std::to_string(compressed) + " bytes of records run past the Chunk");
  }
  const auto bound = static_cast<std::uint64_t>(config_.max_chunk_bytes);
  if (uncompressed > bound || compressed > bound) {
    fail(content + 16, "a Chunk of " + std::to_string(std::max(uncompressed, compressed)) +
                           " bytes is over the bound of " + std::to_string(bound));
  }
  if (compression != "" && compression != "zstd" && compression != "lz4") {
    fail(content + 32, "a Chunk compressed with '" + std::string(compression) + "'; only zstd and lz4 are read");
  }
  if (std::find(compressions_.begin(), compressions_.end(), compression) == compressions_.end() && !indexed_) {
    compressions_.emplace_back(compression);
  }
  if (chunk_.size() < uncompressed) chunk_.resize(uncompressed);
  const std::span<std::uint8_t> out(chunk_.data(), uncompressed);
  if (compression.empty()) {
    if (compressed != uncompressed) {
      fail(content + 16, "an uncompressed Chunk of " + std::to_string(compressed) + " bytes declares " +
                             std::to_string(uncompressed));
    }
    if (!read_at(records, out.data(), out.size())) fail(records, "cannot read the Chunk's records");
  } else {
    if (compressed_.size() < compressed) compressed_.resize(compressed);
    if (!read_at(records, compressed_.data(), compressed)) fail(records, "cannot read the Chunk's records");
    const std::string problem = decompress_chunk(compression, {compressed_.data(), compressed}, out);
    if (!problem.empty()) fail(records, "a Chunk that does not decompress: " + problem);
  }
  if (crc != 0 && crc32(out) != crc) fail(content + 24, "a Chunk whose uncompressed CRC does not match its records");
  chunk_offset_ = record;
  chunk_size_ = uncompressed;
  chunk_position_ = 0;
}

bool McapFile::chunk_wanted(std::int64_t record) const {
  const auto it = std::lower_bound(chunk_index_.begin(), chunk_index_.end(), record,
                                   [](const ChunkChannels& c, std::int64_t offset) { return c.offset < offset; });
  if (it == chunk_index_.end() || it->offset != record || !it->channels_known) return true;
  return std::any_of(it->channels.begin(), it->channels.end(), [&](std::uint16_t channel) {
    return channel < topic_by_channel_.size() && topic_by_channel_[channel] >= 0 &&
           selected_[static_cast<std::size_t>(topic_by_channel_[channel])];
  });
}

std::string McapFile::compression() const {
  std::vector<std::string> names;
  for (const std::string& c : compressions_) names.push_back(c.empty() ? "none" : c);
  std::sort(names.begin(), names.end());
  names.erase(std::unique(names.begin(), names.end()), names.end());
  if (names.empty()) return "none";
  std::string text;
  for (const std::string& n : names) text += (text.empty() ? "" : ",") + n;
  return text;
}

void McapFile::select(std::span<const std::size_t> topics) {
  selected_.assign(topics_.size(), false);
  for (const std::size_t t : topics) {
    if (t >= topics_.size()) {
      throw ConfigError("McapFile::select: topic " + std::to_string(t) + " of " + std::to_string(topics_.size()));
    }
    selected_[t] = true;
  }
  position_ = data_start_;
  chunk_offset_ = -1;
}

bool McapFile::next(BagMessage& message) {
  while (true) {
    if (chunk_offset_ >= 0) {
      while (chunk_position_ < chunk_size_) {
        const std::size_t in = chunk_position_;
        if (chunk_size_ - in < record_prefix) {
          fail(chunk_offset_, "chunk: its records end inside a record's opcode and length");
        }
        const std::uint64_t n = load_u64(chunk_.data() + in + 1);
        if (n > chunk_size_ - in - record_prefix) {
          fail(chunk_offset_, "chunk: the record at uncompressed byte " + std::to_string(in) + " runs past the chunk");
        }
        chunk_position_ = in + record_prefix + n;
        if (chunk_[in] != Opcode::message) continue;
        FieldReader fields({chunk_.data() + in + record_prefix, n}, static_cast<std::int64_t>(in + record_prefix),
                           name_, chunk_offset_);
        if (n < message_fields) fields.fail(fields.offset(), "a Message shorter than its fixed fields");
        const std::size_t topic = topic_of(fields.u16(), chunk_offset_);
        if (!selected_[topic]) continue;
        (void)fields.u32();  // sequence
        message.topic = topic;
        message.record_time_ns = fields.i64("log_time");
        (void)fields.u64();  // publish_time
        message.payload = fields.rest();
        message.offset = chunk_offset_;
        return true;
      }
      chunk_offset_ = -1;
    }
    if (data_end_ - position_ < record_prefix) {
      if (position_ != data_end_) fail(position_, "the data section ends inside a record's opcode and length");
      return false;
    }
    std::uint8_t prefix[record_prefix];
    const std::int64_t record = position_;
    if (!read_at(record, prefix, sizeof prefix)) fail(record, "cannot read the record");
    const std::uint64_t length = load_u64(prefix + 1);
    if (length > static_cast<std::uint64_t>(data_end_ - record - record_prefix)) {
      fail(record, "a record of " + std::to_string(length) + " bytes runs past the data section");
    }
    position_ = record + record_prefix + static_cast<std::int64_t>(length);
    if (prefix[0] == Opcode::data_end) {
      position_ = data_end_;
    } else if (prefix[0] == Opcode::chunk) {
      if (chunk_wanted(record)) load_chunk(record, length);
    } else if (prefix[0] == Opcode::message) {
      if (static_cast<std::int64_t>(length) > config_.max_record_bytes) {
        fail(record, "a Message of " + std::to_string(length) + " bytes is over the bound of " +
                         std::to_string(config_.max_record_bytes));
      }
      if (record_.size() < length) record_.resize(length);
      const std::int64_t content = record + record_prefix;
      if (!read_at(content, record_.data(), length)) fail(content, "cannot read the Message");
      FieldReader fields({record_.data(), length}, content, name_);
      if (length < message_fields) fields.fail(content, "a Message shorter than its fixed fields");
      const std::size_t topic = topic_of(fields.u16(), record);
      if (!selected_[topic]) continue;
      (void)fields.u32();  // sequence
      message.topic = topic;
      message.record_time_ns = fields.i64("log_time");
      (void)fields.u64();  // publish_time
      message.payload = fields.rest();
      message.offset = record;
      return true;
    }
  }
}

}  // namespace evalt
