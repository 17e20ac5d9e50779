// `convert_event_file` from each format to AEDAT4 and back to CSV keeps every event's time,
// position and polarity; `describe_event_file` names each format.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "evalt/io/events/csv_event_reader.hpp"
#include "evalt/io/events/event_file.hpp"
#include "evalt/io/events/event_file_info.hpp"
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

}  // namespace
}  // namespace evalt
