#pragma once
// What the recording tests expect, read from the CSV files the independent writers (node, Python)
// leave beside their recordings, and the comparisons: exact, value by value.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

#include "evalt/core/event.hpp"
#include "evalt/core/samples.hpp"

namespace evalt::test {

/// The rows of a CSV file after its header, each field parsed by strtod (exact for the
/// shortest round-trip text both writers print) or as an integer for the time.
inline std::vector<std::vector<std::string>> csv_rows(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::vector<std::vector<std::string>> rows;
  std::string line;
  if (!std::getline(in, line)) ADD_FAILURE() << "no header in " << path;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    std::vector<std::string> row;
    std::stringstream s(line);
    for (std::string field; std::getline(s, field, ',');) row.push_back(field);
    rows.push_back(row);
  }
  return rows;
}

inline double number(const std::string& s) { return std::strtod(s.c_str(), nullptr); }
inline std::int64_t integer(const std::string& s) { return std::strtoll(s.c_str(), nullptr, 10); }

inline EventBuffer expected_events(const std::filesystem::path& path) {
  EventBuffer out;
  for (const auto& r : csv_rows(path))
    out.push_back({integer(r.at(0)), static_cast<std::uint16_t>(integer(r.at(1))),
                   static_cast<std::uint16_t>(integer(r.at(2))), static_cast<std::uint8_t>(integer(r.at(3)))});
  return out;
}

inline std::vector<ImuSample> expected_imu(const std::filesystem::path& path) {
  std::vector<ImuSample> out;
  for (const auto& r : csv_rows(path))
    out.push_back({integer(r.at(0)), number(r.at(1)), number(r.at(2)), number(r.at(3)), number(r.at(4)),
                   number(r.at(5)), number(r.at(6))});
  return out;
}

inline std::vector<PoseSample> expected_poses(const std::filesystem::path& path) {
  std::vector<PoseSample> out;
  for (const auto& r : csv_rows(path))
    out.push_back({integer(r.at(0)), number(r.at(1)), number(r.at(2)), number(r.at(3)), number(r.at(4)),
                   number(r.at(5)), number(r.at(6)), number(r.at(7))});
  return out;
}

/// Every event equal, the first difference named.
inline void expect_same_events(const EventBuffer& got, const EventBuffer& want, const std::string& what) {
  ASSERT_EQ(got.size(), want.size()) << what;
  for (std::size_t i = 0; i < got.size(); ++i)
    ASSERT_EQ(got[i], want[i]) << what << ": event " << i << " is (" << got[i].t << ", " << got[i].x << ", "
                               << got[i].y << ", " << int(got[i].polarity) << "), want (" << want[i].t << ", "
                               << want[i].x << ", " << want[i].y << ", " << int(want[i].polarity) << ")";
}

inline void expect_same_imu(const std::vector<ImuSample>& got, const std::vector<ImuSample>& want,
                            const std::string& what) {
  ASSERT_EQ(got.size(), want.size()) << what;
  for (std::size_t i = 0; i < got.size(); ++i) {
    const ImuSample &a = got[i], &b = want[i];
    EXPECT_EQ(a.t, b.t) << what << " " << i;
    EXPECT_EQ(a.gx, b.gx) << what << " " << i;
    EXPECT_EQ(a.gy, b.gy) << what << " " << i;
    EXPECT_EQ(a.gz, b.gz) << what << " " << i;
    EXPECT_EQ(a.ax, b.ax) << what << " " << i;
    EXPECT_EQ(a.ay, b.ay) << what << " " << i;
    EXPECT_EQ(a.az, b.az) << what << " " << i;
  }
}

inline void expect_same_poses(const std::vector<PoseSample>& got, const std::vector<PoseSample>& want,
                              const std::string& what) {
  ASSERT_EQ(got.size(), want.size()) << what;
  for (std::size_t i = 0; i < got.size(); ++i) {
    const PoseSample &a = got[i], &b = want[i];
    EXPECT_EQ(a.t, b.t) << what << " " << i;
    EXPECT_EQ(a.px, b.px) << what << " " << i;
    EXPECT_EQ(a.py, b.py) << what << " " << i;
    EXPECT_EQ(a.pz, b.pz) << what << " " << i;
    EXPECT_EQ(a.qx, b.qx) << what << " " << i;
    EXPECT_EQ(a.qy, b.qy) << what << " " << i;
    EXPECT_EQ(a.qz, b.qz) << what << " " << i;
    EXPECT_EQ(a.qw, b.qw) << what << " " << i;
  }
}

/// A fresh folder of this process under the temporary directory.
inline std::filesystem::path scratch_dir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / (name + "-" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

}  // namespace evalt::test
