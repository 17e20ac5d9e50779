// Writes the recordings of recording_fixtures.hpp into a folder for the CLI tests
// (tests/cli/recordings_cli_test.cmake): NAME, NAME.expected.csv (its events as `evalt convert`
// writes CSV), cut_NAME (NAME cut off inside its data), and two_event_topics.bag.
#include <filesystem>
#include <iostream>

#include "io/recordings/recording_fixtures.hpp"

int main(int argc, char** argv) {
  using namespace evalt;
  if (argc != 2) {
    std::cerr << "usage: recording_fixture_writer DIR\n";
    return 2;
  }
  const std::filesystem::path dir = argv[1];
  std::filesystem::create_directories(dir);
  for (const test::RecordingFixture& f : test::recording_fixtures()) {
    test::write_file(dir / f.name, f.bytes);
    test::write_file(dir / (f.name + ".expected.csv"), test::events_csv(f.events));
    // 299 bytes off the end: inside a record or word of every format (2, 4 and 8 bytes).
    test::write_file(dir / ("cut_" + f.name), f.bytes.substr(0, f.bytes.size() - 299));
  }
  test::Ros1BagWriter w;
  const char* md5 = "5e8beee5a6c107e504c2e78903c224b8";
  w.connections = {{0, "/dvs/events", "dvs_msgs/EventArray", md5, ""}, {1, "/dvs2/events", "dvs_msgs/EventArray", md5, ""}};
  const EventBuffer events = test::prophesee::random_events(40, 64, 48, 1'000'000, 5, 9);
  const std::vector<test::Bytes> messages = test::event_arrays(events, 64, 48, false, 10);
  w.chunks.emplace_back();
  for (std::size_t k = 0; k < messages.size(); ++k)
    w.chunks.back().push_back({static_cast<std::uint32_t>(k % 2), 1'000'000'000 + k, messages[k]});
  test::write_file(dir / "two_event_topics.bag", w.bytes());
  std::cout << "wrote " << dir.string() << "\n";
  return 0;
}
