#include "evalt/io/bags/ros2_sqlite.hpp"

#include <algorithm>
#include <cstdio>
#include <system_error>

#include <sqlite3.h>
#include <yaml-cpp/yaml.h>

#include "evalt/core/error.hpp"

namespace evalt {
namespace {

/// The `file:` URI of `path`, for `immutable=1`: SQLite then takes no lock and reads no
/// journal, so it writes nothing beside a bag that may sit on a read-only medium.
std::string immutable_uri(const std::filesystem::path& path) {
  std::error_code ec;
  std::filesystem::path absolute = std::filesystem::absolute(path, ec);
  if (ec) absolute = path;
  std::string uri = "file:";
  for (const unsigned char c : absolute.string()) {
    const bool plain = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '/' ||
                       c == '-' || c == '.' || c == '_' || c == '~';
    if (plain) {
      uri += static_cast<char>(c);
    } else {
      char escaped[4];
      std::snprintf(escaped, sizeof escaped, "%%%02X", c);
      uri += escaped;
    }
  }
  return uri + "?immutable=1";
}

/// A statement finalized on every path out.
struct Statement {
  sqlite3_stmt* s = nullptr;
  ~Statement() { sqlite3_finalize(s); }
};

[[noreturn]] void fail_yaml(const std::string& source, const YAML::Node& node, const std::string& message) {
  const YAML::Mark mark = node.Mark();
  if (mark.is_null()) throw InputError(source, message);
  throw InputError(source, mark.line + 1, mark.column + 1, message);
}

std::string yaml_text(const std::string& source, const YAML::Node& parent, const char* key) {
  const YAML::Node node = parent[key];
  if (!node || !node.IsScalar()) fail_yaml(source, node ? node : parent, std::string("expected a text '") + key + "'");
  return node.as<std::string>();
}

}  // namespace

Ros2SqliteBag::Ros2SqliteBag(const std::filesystem::path& path, Config config) : config_(config) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    read_metadata(path);
  } else {
    if (!std::filesystem::is_regular_file(path, ec)) throw InputError(path.string(), "no such file");
    files_.push_back(path);
  }
  for (std::size_t i = 0; i < files_.size(); ++i) open_file(i, true);
  close_file();
  std::vector<std::size_t> all(topics_.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = i;
  select(all);
}

Ros2SqliteBag::~Ros2SqliteBag() { close_file(); }

void Ros2SqliteBag::read_metadata(const std::filesystem::path& folder) {
  const std::filesystem::path metadata = folder / "metadata.yaml";
  const std::string source = metadata.string();
  std::error_code ec;
  if (!std::filesystem::is_regular_file(metadata, ec)) {
    throw InputError(folder.string(), "a bag folder without metadata.yaml");
  }
  YAML::Node root;
  try {
    root = YAML::LoadFile(source);
  } catch (const YAML::ParserException& e) {
    throw InputError(source, e.mark.line + 1, e.mark.column + 1, e.msg);
  } catch (const YAML::Exception& e) {
    throw InputError(source, e.what());
  }
  try {
    const YAML::Node info = root["rosbag2_bagfile_information"];
    if (!info || !info.IsMap()) throw InputError(source, "no 'rosbag2_bagfile_information': not a rosbag2 bag");
    const std::string storage = yaml_text(source, info, "storage_identifier");
    if (storage != "sqlite3") {
      fail_yaml(source, info["storage_identifier"],
                "storage '" + storage + "': only 'sqlite3' is read here (an 'mcap' bag: open its .mcap file)");
    }
    if (const YAML::Node c = info["compression_format"]; c && c.IsScalar() && !c.as<std::string>().empty()) {
      fail_yaml(source, c, "a compressed bag ('" + c.as<std::string>() + "'): decompress it with `ros2 bag convert`");
    }
    const YAML::Node paths = info["relative_file_paths"];
    if (!paths || !paths.IsSequence() || paths.size() == 0) {
      fail_yaml(source, paths ? paths : info, "expected 'relative_file_paths', a list of .db3 files");
    }
    for (const YAML::Node& p : paths) {
      if (!p.IsScalar()) fail_yaml(source, p, "expected a file name");
      // The bag's files lie in its folder: a path out of it would read another bag, or any file.
      const std::filesystem::path relative(p.as<std::string>());
      if (relative.is_absolute() || relative.lexically_normal().string().starts_with("..")) {
        fail_yaml(source, p, "'" + relative.string() + "' is not a file in the bag's folder");
      }
      std::filesystem::path file = folder / relative;
      // Early rosbag2 wrote the paths with the bag's folder in front.
      if (!std::filesystem::exists(file, ec) &&
          std::filesystem::exists(folder.parent_path() / p.as<std::string>(), ec)) {
        file = folder.parent_path() / p.as<std::string>();
      }
      if (!std::filesystem::is_regular_file(file, ec)) fail_yaml(source, p, "no such file: " + file.string());
      files_.push_back(file);
    }
    const YAML::Node listed = info["topics_with_message_count"];
    if (listed && listed.IsSequence()) {
      counts_from_metadata_ = true;
      for (const YAML::Node& entry : listed) {
        const YAML::Node topic = entry["topic_metadata"];
        if (!topic || !topic.IsMap()) fail_yaml(source, entry, "expected 'topic_metadata'");
        const std::size_t t = add_topic(yaml_text(source, topic, "name"), yaml_text(source, topic, "type"),
                                        yaml_text(source, topic, "serialization_format"), source);
        const YAML::Node count = entry["message_count"];
        if (!count || !count.IsScalar()) fail_yaml(source, entry, "expected 'message_count'");
        topics_[t].messages = count.as<std::int64_t>();
        if (topics_[t].messages < 0) fail_yaml(source, count, "a negative message count");
      }
    }
  } catch (const YAML::Exception& e) {
    throw InputError(source, e.mark.line + 1, e.mark.column + 1, e.msg);
  }
}

std::size_t Ros2SqliteBag::add_topic(const std::string& name, const std::string& type, const std::string& serialization,
                                     const std::string& source) {
  if (serialization != "cdr") {
    throw InputError(
        source, "topic '" + name + "' has serialization format '" + serialization + "'; only ROS 2's 'cdr' is read");
  }
  for (std::size_t i = 0; i < topics_.size(); ++i) {
    if (topics_[i].name == name) return i;
  }
  BagTopic topic;
  topic.name = name;
  topic.type = type;
  topic.messages = -1;  // until metadata.yaml or the database says
  topics_.push_back(std::move(topic));
  selected_.push_back(true);
  return topics_.size() - 1;
}

void Ros2SqliteBag::fail_sqlite(const std::string& what) const {
  throw InputError(db_name_, what + ": " + (db_ != nullptr ? sqlite3_errmsg(db_) : "SQLite"));
}

void Ros2SqliteBag::close_file() {
  sqlite3_finalize(statement_);
  statement_ = nullptr;
  if (db_ != nullptr) sqlite3_close(db_);
  db_ = nullptr;
}

void Ros2SqliteBag::open_file(std::size_t index, bool count) {
  close_file();
  db_name_ = files_[index].string();
  if (sqlite3_open_v2(immutable_uri(files_[index]).c_str(), &db_, SQLITE_OPEN_READONLY | SQLITE_OPEN_URI, nullptr) !=
      SQLITE_OK) {
    fail_sqlite("cannot open it as SQLite");
  }
  topic_by_id_.clear();
  {
    Statement topics;
    if (sqlite3_prepare_v2(db_, "SELECT id, name, type, serialization_format FROM topics", -1, &topics.s, nullptr) !=
        SQLITE_OK) {
      fail_sqlite("not a rosbag2 database (its table 'topics')");
    }
    int rc = 0;
    while ((rc = sqlite3_step(topics.s)) == SQLITE_ROW) {
      const sqlite3_int64 id = sqlite3_column_int64(topics.s, 0);
      std::string fields[3];
      for (int c = 0; c < 3; ++c) {
        const unsigned char* text = sqlite3_column_text(topics.s, c + 1);
        if (sqlite3_column_type(topics.s, 0) != SQLITE_INTEGER || text == nullptr) {
          throw InputError(db_name_, "topics row id " + std::to_string(id) + ": a missing id, name, type or format");
        }
        fields[c] = reinterpret_cast<const char*>(text);
      }
      const std::size_t t =
          add_topic(fields[0], fields[1], fields[2], db_name_ + ": topics row id " + std::to_string(id));
      topic_by_id_.emplace_back(id, t);
    }
    if (rc != SQLITE_DONE) fail_sqlite("reading the table 'topics'");
  }
  std::sort(topic_by_id_.begin(), topic_by_id_.end());
  for (std::size_t i = 1; i < topic_by_id_.size(); ++i) {
    if (topic_by_id_[i].first == topic_by_id_[i - 1].first) {
      throw InputError(db_name_, "topics row id " + std::to_string(topic_by_id_[i].first) + " appears twice");
    }
  }
  if (!count) return;
  Statement totals;
  if (sqlite3_prepare_v2(db_, "SELECT COUNT(*), MIN(timestamp), MAX(timestamp) FROM messages", -1, &totals.s,
                         nullptr) != SQLITE_OK ||
      sqlite3_step(totals.s) != SQLITE_ROW) {
    fail_sqlite("not a rosbag2 database (its table 'messages')");
  }
  const std::int64_t n = sqlite3_column_int64(totals.s, 0);
  if (n > 0) {
    const std::int64_t first = sqlite3_column_int64(totals.s, 1), last = sqlite3_column_int64(totals.s, 2);
    start_ns_ = message_count_ == 0 ? first : std::min(start_ns_, first);
    end_ns_ = message_count_ == 0 ? last : std::max(end_ns_, last);
    message_count_ += n;
  }
  if (counts_from_metadata_) return;
  Statement per_topic;
  if (sqlite3_prepare_v2(db_, "SELECT topic_id, COUNT(*) FROM messages GROUP BY topic_id", -1, &per_topic.s, nullptr) !=
      SQLITE_OK) {
    fail_sqlite("counting the messages");
  }
  int rc = 0;
  while ((rc = sqlite3_step(per_topic.s)) == SQLITE_ROW) {
    const std::int64_t id = sqlite3_column_int64(per_topic.s, 0);
    const auto it = std::lower_bound(topic_by_id_.begin(), topic_by_id_.end(), std::make_pair(id, std::size_t{0}));
    if (it == topic_by_id_.end() || it->first != id) {
      Statement first;
      std::int64_t row = -1;
      if (sqlite3_prepare_v2(db_, "SELECT MIN(id) FROM messages WHERE topic_id = ?", -1, &first.s, nullptr) ==
              SQLITE_OK &&
          sqlite3_bind_int64(first.s, 1, id) == SQLITE_OK && sqlite3_step(first.s) == SQLITE_ROW) {
        row = sqlite3_column_int64(first.s, 0);
      }
      throw InputError(db_name_, "messages row id " + std::to_string(row) + ": topic_id " + std::to_string(id) +
                                     " is not in the table 'topics'");
    }
    BagTopic& topic = topics_[it->second];
    topic.messages = std::max<std::int64_t>(topic.messages, 0) + sqlite3_column_int64(per_topic.s, 1);
  }
  if (rc != SQLITE_DONE) fail_sqlite("counting the messages");
  for (const auto& [id, t] : topic_by_id_) {
    if (topics_[t].messages < 0) topics_[t].messages = 0;
  }
}

void Ros2SqliteBag::select(std::span<const std::size_t> topics) {
  selected_.assign(topics_.size(), false);
  for (const std::size_t t : topics) {
    if (t >= topics_.size()) {
      throw ConfigError("Ros2SqliteBag::select: topic " + std::to_string(t) + " of " + std::to_string(topics_.size()));
    }
    selected_[t] = true;
  }
  close_file();
  file_ = 0;
}

bool Ros2SqliteBag::next(BagMessage& message) {
  while (true) {
    if (statement_ == nullptr) {
      if (file_ >= files_.size()) return false;
      open_file(file_, false);
      const char* sql = config_.order_by_timestamp
                            ? "SELECT id, topic_id, timestamp, data FROM messages ORDER BY timestamp, id"
                            : "SELECT id, topic_id, timestamp, data FROM messages ORDER BY id";
      if (sqlite3_prepare_v2(db_, sql, -1, &statement_, nullptr) != SQLITE_OK) {
        fail_sqlite("not a rosbag2 database (its table 'messages')");
      }
    }
    const int rc = sqlite3_step(statement_);
    if (rc == SQLITE_DONE) {
      close_file();
      ++file_;
      continue;
    }
    if (rc != SQLITE_ROW) fail_sqlite("reading the messages");
    const std::int64_t id = sqlite3_column_int64(statement_, 0);
    const std::int64_t topic_id = sqlite3_column_int64(statement_, 1);
    const auto it =
        std::lower_bound(topic_by_id_.begin(), topic_by_id_.end(), std::make_pair(topic_id, std::size_t{0}));
    if (sqlite3_column_type(statement_, 1) != SQLITE_INTEGER || it == topic_by_id_.end() || it->first != topic_id) {
      throw InputError(db_name_, "messages row id " + std::to_string(id) + ": topic_id " + std::to_string(topic_id) +
                                     " is not in the table 'topics'");
    }
    if (!selected_[it->second]) continue;
    if (sqlite3_column_type(statement_, 2) != SQLITE_INTEGER) {
      throw InputError(db_name_, "messages row id " + std::to_string(id) + ": the timestamp is not an integer");
    }
    const int type = sqlite3_column_type(statement_, 3);
    if (type != SQLITE_BLOB && type != SQLITE_NULL) {
      throw InputError(db_name_, "messages row id " + std::to_string(id) + ": the data is not a blob");
    }
    const void* data = sqlite3_column_blob(statement_, 3);
    const int size = sqlite3_column_bytes(statement_, 3);
    message.topic = it->second;
    message.record_time_ns = sqlite3_column_int64(statement_, 2);
    message.payload = {static_cast<const std::uint8_t*>(data), data == nullptr ? 0u : static_cast<std::size_t>(size)};
    message.offset = -1;
    location_.assign(db_name_).append(" row ").append(std::to_string(id));
    message.location = location_;
    return true;
  }
}

}  // namespace evalt
