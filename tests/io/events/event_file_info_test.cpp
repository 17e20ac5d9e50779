#include "evalt/io/events/event_file_info.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "evalt/core/error.hpp"
#include "test_util.hpp"

namespace evalt {
namespace {

TEST(EventFileInfo, SummarisesACsvFile) {
  test::TempDir dir;
  const auto info = describe_event_file(dir.write("e.csv", "t,x,y,p\n1000000,3,4,1\n1500000,9,2,0\n3000000,0,7,1\n"));
  EXPECT_EQ(info.format, "csv");
  EXPECT_EQ(info.event_count, 3);
  EXPECT_EQ(info.on_count, 2);
  EXPECT_EQ(info.first_t, 1000000);
  EXPECT_EQ(info.last_t, 3000000);
  EXPECT_EQ(info.resolution, cv::Size(10, 8));
  EXPECT_DOUBLE_EQ(info.duration_s(), 2.0);
  EXPECT_DOUBLE_EQ(info.mean_meps(), 1.5e-6);
}

TEST(EventFileInfo, EmptyFileHasNoEvents) {
  test::TempDir dir;
  const auto info = describe_event_file(dir.write("e.csv", "t,x,y,p\n"));
  EXPECT_EQ(info.event_count, 0);
  EXPECT_EQ(info.mean_meps(), 0.0);
}

}  // namespace
}  // namespace evalt

namespace evalt {
namespace {

TEST(EventFileInfo, TheShippedFixtureHasItsKnownContents) {
  const std::filesystem::path fixture = std::filesystem::path(EVALT_DATA_DIR) / "sample_events.csv";
  ASSERT_TRUE(std::filesystem::exists(fixture)) << "bundled fixture missing: " << fixture;
  const auto info = describe_event_file(fixture);
  EXPECT_EQ(info.event_count, 9852);
  EXPECT_EQ(info.on_count, 4927);
  EXPECT_EQ(info.first_t, 1000020);
  EXPECT_EQ(info.last_t, 1099998);
  EXPECT_EQ(info.resolution, cv::Size(64, 48));
}

}  // namespace
}  // namespace evalt

namespace evalt {
namespace {

TEST(EventFileInfo, ACharacterDeviceIsNamedAndNeverReadForever) {
  // /dev/zero reads zeros without end: what it is is said before anything reads it.
  ASSERT_TRUE(std::filesystem::is_character_file("/dev/zero"));
  const std::string error = test::error_of([] { describe_event_file("/dev/zero"); });
  EXPECT_NE(error.find("/dev/zero: a character device, not an event file"), std::string::npos) << error;
}

TEST(EventFileInfo, AFileOfAnotherKindIsNamedByItsFirstBytes) {
  test::TempDir dir;
  // A PX4 log or an AEDAT4 file by its magic, whatever its name: the error says what it is.
  const auto ulog = dir.write("flight.bin", std::string("ULog\x01\x12\x35\x01", 8) + std::string(8, '\0'));
  EXPECT_NE(test::error_of([&] {
              describe_event_file(ulog);
            }).find("byte 0: a PX4 ULog (it starts \\x55\\x4c\\x6f\\x67\\x01\\x12\\x35, ULog's magic)"),
            std::string::npos);
  const auto aedat = dir.write("events.dat", "#!AER-DAT4.0\r\n");
  EXPECT_NE(test::error_of([&] { describe_event_file(aedat); }).find("byte 0: an AEDAT4 file (it starts #!AER-DAT4"),
            std::string::npos);
  // Zeros are neither: binary, which no CSV or TXT file is, and said so before any line is read.
  const auto zeros = dir.write("zeros", std::string(4096, '\0'));
  const std::string error = test::error_of([&] { describe_event_file(zeros); });
  EXPECT_NE(error.find("not a ULog, AEDAT4, CSV or TXT event file"), std::string::npos) << error;
}

}  // namespace
}  // namespace evalt
