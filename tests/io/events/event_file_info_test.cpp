#include "evalt/io/events/event_file_format.hpp"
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
  // An AEDAT4 file under another name is read as one: here, cut inside its magic line.
  const auto aedat = dir.write("events.dat", "#!AER-DAT4.0\r\n");
  EXPECT_NE(test::error_of([&] { describe_event_file(aedat); }).find("events.dat: byte 0: too short for an AEDAT 4.0"),
            std::string::npos);
  // Versions no reader here reads are refused by name.
  const auto aedat1 = dir.write("old.aedat", "#!AER-DAT1.0\r\n");
  EXPECT_NE(test::error_of([&] { describe_event_file(aedat1); }).find("an AEDAT file of version '1.0'"),
            std::string::npos);
  const auto bag12 = dir.write("old.bag", "#ROSBAG V1.2\n");
  EXPECT_NE(test::error_of([&] { describe_event_file(bag12); }).find("a ROS bag of version '1.2'"), std::string::npos);
  // Zeros are none of them: binary, which no CSV or TXT file is, and said so before any line is read.
  const auto zeros = dir.write("zeros", std::string(4096, '\0'));
  const std::string error = test::error_of([&] { describe_event_file(zeros); });
  EXPECT_NE(error.find("not an event file evalt reads (it starts \\x00"), std::string::npos) << error;
  // A folder is a ROS 2 bag's only with its metadata.yaml.
  EXPECT_NE(test::error_of([&] { describe_event_file(dir.path()); }).find("is a folder, but no ROS 2 bag"),
            std::string::npos);
}

TEST(EventFileInfo, EachFormatIsToldByItsFirstBytesWhateverItsName) {
  test::TempDir dir;
  const std::pair<std::string, EventFileFormat> cases[] = {
      {"#!AER-DAT2.0\r\n", EventFileFormat::jaer_aedat},
      {"#!AER-DAT3.1\r\n", EventFileFormat::jaer_aedat},
      {"#!AER-DAT4.0\r\n", EventFileFormat::aedat4},
      {"#ROSBAG V2.0\n", EventFileFormat::ros1_bag},
      {std::string("\x89MCAP0\r\n", 8), EventFileFormat::mcap},
      {std::string("SQLite format 3\0", 16), EventFileFormat::ros2_sqlite},
      {"% evt 3.0\n% geometry 640x480\n% end\n", EventFileFormat::prophesee_raw},
      {"% Data file containing Event2D events\n", EventFileFormat::prophesee_dat},
      {"t,x,y,p\n1,2,3,1\n", EventFileFormat::text},
  };
  int i = 0;
  for (const auto& [head, format] : cases) {
    const auto path = dir.write("recording" + std::to_string(i++) + ".bin", head);
    EXPECT_EQ(detect_event_file_format(path), format) << head;
  }
  // The AEDAT4 name wins over the bytes: its reader says what is wrong with them.
  EXPECT_EQ(detect_event_file_format(dir.write("damaged.aedat4", "junk")), EventFileFormat::aedat4);
  std::filesystem::create_directory(dir.path() / "bag");
  dir.write("bag/metadata.yaml", "rosbag2_bagfile_information: {}\n");
  EXPECT_EQ(detect_event_file_format(dir.path() / "bag"), EventFileFormat::ros2_sqlite);
}

}  // namespace
}  // namespace evalt
