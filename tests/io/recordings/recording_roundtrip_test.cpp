// `convert_event_file` from each format to AEDAT4 and back to CSV keeps every event's time,
// position and polarity; `describe_event_file` names each format.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "evalt/core/error.hpp"
#include "evalt/io/events/csv_event_reader.hpp"
#include "evalt/io/events/event_file.hpp"
#include "evalt/io/events/event_file_info.hpp"
#include "evalt/io/flights/recording_folder.hpp"
#include "io/recordings/recording_expectations.hpp"
#include "io/recordings/recording_fixtures.hpp"

namespace evalt {
namespace {

namespace fs = std::filesystem;

std::string contents(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(RecordingRoundTrip, EveryFormatToAedat4AndBackToCsvKeepsEveryEvent) {
  const fs::path dir = test::scratch_dir("evalt-recording-roundtrip");
  for (const test::RecordingFixture& f : test::recording_fixtures()) {
    SCOPED_TRACE(f.name);
    const fs::path in = dir / f.name;
    test::write_file(in, f.bytes);
    EventFileReader direct(in);
    test::expect_same_events(read_all(direct), f.events, f.name + " read");
    EXPECT_EQ(describe_event_file(in).format, f.format);
    EXPECT_EQ(describe_event_file(in).event_count, static_cast<std::int64_t>(f.events.size()));
    for (const char* compression : {"lz4", "zstd", "none"}) {
      const fs::path aedat4 = dir / (f.name + "." + compression + ".aedat4"), csv = dir / (f.name + ".csv");
      EventFileConversion conversion;
      conversion.compression = compression;
      convert_event_file(in, aedat4, conversion);
      EventFileReader back(aedat4);
      // A CSV declares no size: the bounding box of its events.
      if (direct.resolution_declared()) {
        EXPECT_EQ(back.resolution(), direct.resolution());
      }
      convert_event_file(aedat4, csv);
      // Byte for byte what the encoded events are, as CSV.
      EXPECT_EQ(contents(csv), test::events_csv(f.events)) << compression;
      CsvEventReader again(csv);
      test::expect_same_events(read_all(again), f.events, f.name + " via AEDAT4 " + compression);
    }
  }
  // AEDAT4 itself, to AEDAT4 again and to CSV.
  const fs::path csv = dir / "events.csv", a = dir / "a.aedat4", b = dir / "b.aedat4", c = dir / "c.csv";
  convert_event_file(csv, a);
  EXPECT_EQ(describe_event_file(a).format, "aedat4");
  EventFileConversion high;
  high.compression = "zstd-high";
  convert_event_file(a, b, high);
  convert_event_file(b, c);
  EXPECT_EQ(contents(c), contents(csv));
  fs::remove_all(dir);
}

// A size given for a recording that declares another is refused, never silently ignored (the
// AEDAT4 written would hold events outside its sensor); the same size is harmless. No output is
// left.
TEST(RecordingRoundTrip, AGivenSensorSizeIsRefusedWhereTheRecordingDeclaresAnother) {
  const fs::path dir = test::scratch_dir("evalt-recording-size");
  for (const test::RecordingFixture& f : test::recording_fixtures()) {
    if (f.format == "csv") continue;
    SCOPED_TRACE(f.name);
    const fs::path in = dir / f.name, out = dir / (f.name + ".aedat4");
    test::write_file(in, f.bytes);
    EventFileConversion small;
    small.resolution = cv::Size(10, 10);
    EXPECT_THROW(convert_event_file(in, out, small), ConfigError);
    EXPECT_THROW(convert_event_file(in, dir / (f.name + ".csv"), small), ConfigError);
    EXPECT_THROW(write_recording_folder(in, dir / (f.name + ".folder"), small), ConfigError);
    EXPECT_FALSE(fs::exists(out));
    EXPECT_FALSE(fs::exists(dir / (f.name + ".csv")));
    EXPECT_FALSE(fs::exists(dir / (f.name + ".folder")));
    EventFileConversion same;
    same.resolution = EventFileReader(in).resolution();
    convert_event_file(in, out, same);
    EventFileReader back(out);
    test::expect_same_events(read_all(back), f.events, f.name + " with its own size");
  }
  fs::remove_all(dir);
}

TEST(RecordingRoundTrip, ASensorLargerThanAedat4HoldsNamesTheRecordingAndLeavesNoFolder) {
  const fs::path dir = test::scratch_dir("evalt-recording-large");
  const EventBuffer events = test::prophesee::random_events(50, 64, 48, 1000, 5, 7);
  const fs::path raw = dir / "large.raw";
  test::write_file(raw, test::prophesee::raw_header("3.0", "", 40000, 48) + test::prophesee::encode_evt3(events, 0));
  try {
    write_recording_folder(raw, dir / "folder");
    ADD_FAILURE() << "a 40000-pixel-wide sensor was written to AEDAT4";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("large.raw"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(dir / "folder"));
  EXPECT_THROW(convert_event_file(raw, dir / "large.aedat4"), InputError);
  EXPECT_FALSE(fs::exists(dir / "large.aedat4"));
  fs::remove_all(dir);
}

// Converting into a folder that holds another recording's IMU and poses removes them when this
// recording has none: they would be read beside events they do not belong to.
TEST(RecordingRoundTrip, AFolderKeepsNoIMUOrPosesOfAnEarlierRecording) {
  const fs::path dir = test::scratch_dir("evalt-recording-stale");
  const fs::path folder = dir / "flight";
  fs::create_directories(folder);
  test::write_file(folder / "imu.csv", "t,gx,gy,gz,ax,ay,az\n1,0,0,0,0,0,9.81\n");
  test::write_file(folder / "poses.csv", "t,px,py,pz,qx,qy,qz,qw\n1,0,0,0,0,0,0,1\n");
  for (const test::RecordingFixture& f : test::recording_fixtures()) {
    if (f.name != "evt3.raw") continue;
    test::write_file(dir / f.name, f.bytes);
    const RecordingFolderSummary s = write_recording_folder(dir / f.name, folder);
    EXPECT_EQ(s.events, static_cast<std::int64_t>(f.events.size()));
    EXPECT_EQ(s.removed, (std::vector<std::string>{"imu.csv", "poses.csv"}));
  }
  EXPECT_TRUE(fs::exists(folder / "events.aedat4"));
  EXPECT_FALSE(fs::exists(folder / "imu.csv"));
  EXPECT_FALSE(fs::exists(folder / "poses.csv"));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace evalt
