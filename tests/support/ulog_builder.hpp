#pragma once
// Builds ULog files byte by byte for tests: every message written as the format lays it out,
// so that a test can make the cases a real log rarely has (nesting, appended data, damage).

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include <vector>

namespace evalt::test {

/// `v` as the little-endian bytes a ULog message holds.
template <class T>
std::string bytes_of(T v) {
  std::string s(sizeof v, '\0');
  std::memcpy(s.data(), &v, sizeof v);
  return s;
}

class UlogBuilder {
public:
  explicit UlogBuilder(std::uint64_t start_us = 1000, bool flag_bits = true) {
    bytes_ = {0x55, 0x4c, 0x6f, 0x67, 0x01, 0x12, 0x35, 0x01};
    put(start_us);
    if (flag_bits) {
      flag_bits_at_ = bytes_.size();
      message('B', std::string(40, '\0'));
    }
  }

  template <class T>
  static void append(std::string& out, T v) {
    out += bytes_of(v);
  }

  UlogBuilder& message(char type, std::string_view payload) {
    put(static_cast<std::uint16_t>(payload.size()));
    bytes_.push_back(static_cast<std::uint8_t>(type));
    bytes_.insert(bytes_.end(), payload.begin(), payload.end());
    return *this;
  }
  UlogBuilder& format(std::string_view text) { return message('F', text); }
  UlogBuilder& info(std::string_view key, std::string_view value) {
    std::string p(1, static_cast<char>(key.size()));
    p.append(key).append(value);
    return message('I', p);
  }
  template <class T>
  UlogBuilder& parameter(std::string_view key, T value) {
    std::string p(1, static_cast<char>(key.size()));
    p.append(key);
    append(p, value);
    return message('P', p);
  }
  UlogBuilder& subscribe(std::uint16_t msg_id, std::uint8_t multi_id, std::string_view topic) {
    std::string p(1, static_cast<char>(multi_id));
    append(p, msg_id);
    p.append(topic);
    return message('A', p);
  }
  UlogBuilder& data(std::uint16_t msg_id, std::string_view body) {
    std::string p;
    append(p, msg_id);
    p.append(body);
    return message('D', p);
  }
  UlogBuilder& logged(std::uint8_t level, std::uint64_t t, std::string_view text) {
    std::string p(1, static_cast<char>(level));
    append(p, t);
    p.append(text);
    return message('L', p);
  }
  UlogBuilder& sync() { return message('S', std::string("\x2F\x73\x13\x20\x25\x0C\xBB\x12", 8)); }
  UlogBuilder& dropout(std::uint16_t ms) {
    std::string p;
    append(p, ms);
    return message('O', p);
  }

  /// Marks the log as holding appended data from here on (the flag bits' first offset).
  UlogBuilder& start_appended_data() {
    bytes_[flag_bits_at_ + 3 + 8] |= 1;
    const std::uint64_t at = bytes_.size();
    std::memcpy(bytes_.data() + flag_bits_at_ + 3 + 16 + 8 * appended_++, &at, sizeof at);
    return *this;
  }

  std::size_t size() const { return bytes_.size(); }
  std::vector<std::uint8_t>& bytes() { return bytes_; }
  std::size_t flag_bits_at() const { return flag_bits_at_; }

  void write(const std::filesystem::path& path, std::size_t cut = std::string::npos) const {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(bytes_.data()), static_cast<std::streamsize>(std::min(cut, bytes_.size())));
  }

private:
  template <class T>
  void put(T v) {
    std::uint8_t b[sizeof v];
    std::memcpy(b, &v, sizeof v);
    for (const std::uint8_t x : b) bytes_.push_back(x);
  }

  std::vector<std::uint8_t> bytes_;
  std::size_t flag_bits_at_ = 0;
  int appended_ = 0;
};

}  // namespace evalt::test
