#include "evalt/core/atomic_file.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <sys/stat.h>
#include <unistd.h>

#include "evalt/core/error.hpp"
#include "test_util.hpp"

namespace evalt {
namespace {

TEST(AtomicOutputFile, AppearsOnlyOnCommit) {
  test::TempDir dir;
  const auto target = dir / "out.csv";
  {
    AtomicOutputFile file(target);
    file.write("hello\n");
    EXPECT_FALSE(std::filesystem::exists(target));
    file.commit();
  }
  EXPECT_EQ(test::read_text(target), "hello\n");
}

TEST(AtomicOutputFile, LeavesNothingWhenAbandoned) {
  test::TempDir dir;
  const auto target = dir / "out.csv";
  try {
    AtomicOutputFile file(target);
    file.write("partial");
    throw std::runtime_error("input went bad half-way");
  } catch (const std::runtime_error&) {}
  EXPECT_FALSE(std::filesystem::exists(target));
  EXPECT_TRUE(std::filesystem::is_empty(dir.path()));
}

TEST(AtomicOutputFile, KeepsAnOlderFileUntilCommit) {
  test::TempDir dir;
  const auto target = dir.write("out.csv", "old");
  {
    AtomicOutputFile file(target);
    file.write("new");
  }
  EXPECT_EQ(test::read_text(target), "old");
}

TEST(AtomicOutputFile, MissingFolderIsAnInputError) {
  test::TempDir dir;
  EXPECT_THROW(AtomicOutputFile(dir / "no" / "such" / "out.csv"), InputError);
}

TEST(AtomicOutputFile, AFolderInTheWayIsAnInputError) {
  test::TempDir dir;
  std::filesystem::create_directory(dir / "sub");
  EXPECT_THROW(AtomicOutputFile(dir / "sub"), InputError);
  EXPECT_THROW(check_output_path(dir / "sub"), InputError);
}

TEST(AtomicOutputFile, ALinkIsFollowedAndStaysALink) {
  test::TempDir dir;
  const auto real = dir.write("real.csv", "old");
  std::filesystem::create_symlink("real.csv", dir / "link.csv");  // relative, as users make them
  {
    AtomicOutputFile file(dir / "link.csv");
    file.write("new");
    file.commit();
  }
  EXPECT_TRUE(std::filesystem::is_symlink(dir / "link.csv"));
  EXPECT_EQ(test::read_text(real), "new");
  // A dangling link: the file it names is created.
  std::filesystem::create_symlink(dir / "later.csv", dir / "dangling.csv");
  {
    AtomicOutputFile file(dir / "dangling.csv");
    file.write("made");
    file.commit();
  }
  EXPECT_TRUE(std::filesystem::is_symlink(dir / "dangling.csv"));
  EXPECT_EQ(test::read_text(dir / "later.csv"), "made");
}

TEST(AtomicOutputFile, AFifoIsWrittenInPlaceNotReplaced) {
  test::TempDir dir;
  const auto fifo = dir / "pipe";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  std::string received;
  std::thread reader([&] { received = test::read_text(fifo); });
  {
    AtomicOutputFile file(fifo);
    EXPECT_FALSE(file.seekable());
    file.write("streamed\n");
    EXPECT_THROW(file.write_at(0, "x"), InputError);
    file.commit();
  }
  reader.join();
  EXPECT_EQ(received, "streamed\n");
  EXPECT_TRUE(std::filesystem::is_fifo(fifo));
  for (const auto& entry : std::filesystem::directory_iterator(dir.path())) {
    EXPECT_EQ(entry.path(), fifo) << "left behind: " << entry.path();
  }
}

TEST(AtomicOutputFile, ALinkPlantedAtATemporaryNameIsNeverFollowed) {
  test::TempDir dir;
  const auto victim = dir.write("victim.txt", "precious");
  const auto out = dir / "trace.csv";
  // Where a temporary name could be guessed (the pid), someone may plant a link to their target.
  std::filesystem::create_symlink(victim, dir / ("trace.csv.partial-" + std::to_string(::getpid())));
  check_output_path(out);
  {
    AtomicOutputFile file(out);
    file.write("the trace\n");
    file.commit();
  }
  EXPECT_EQ(test::read_text(victim), "precious");
  EXPECT_EQ(test::read_text(out), "the trace\n");
}

TEST(AtomicOutputFile, ItsFileHasTheModeOfAFileCreatedInPlace) {
  const mode_t mask = ::umask(0022);
  test::TempDir dir;
  {
    AtomicOutputFile file(dir / "out.csv");
    file.commit();
  }
  struct stat st {};
  ASSERT_EQ(::stat((dir / "out.csv").c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0644u);  // 0666 less the umask, as a file created in place
  ::umask(mask);
}

TEST(AtomicOutputFile, ALoopOfLinksIsAnErrorAndStaysALink) {
  test::TempDir dir;
  std::filesystem::create_symlink(dir / "b", dir / "a");
  std::filesystem::create_symlink(dir / "a", dir / "b");
  const std::string message = test::error_of([&] {
    AtomicOutputFile file(dir / "a");
    file.commit();
  });
  EXPECT_NE(message.find("a loop of symbolic links"), std::string::npos) << message;
  EXPECT_THROW(check_output_path(dir / "a"), InputError);
  EXPECT_TRUE(std::filesystem::is_symlink(dir / "a"));
  EXPECT_TRUE(std::filesystem::is_symlink(dir / "b"));
}

TEST(AtomicOutputFile, AFifoWithoutAReaderIsAnErrorNotASilentWait) {
  test::TempDir dir;
  const auto fifo = dir / "pipe";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const auto start = std::chrono::steady_clock::now();
  const std::string message = test::error_of([&] { AtomicOutputFile file(fifo); });
  EXPECT_NE(message.find("no reader opened this FIFO within 10 s"), std::string::npos) << message;
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(30));
  // A reader that comes within the wait is written to.
  std::string received;
  std::thread reader([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    received = test::read_text(fifo);
  });
  {
    AtomicOutputFile file(fifo);
    file.write("late reader\n");
    file.commit();
  }
  reader.join();
  EXPECT_EQ(received, "late reader\n");
}

TEST(AtomicOutputFile, AFileWhoseFolderTakesNoNewFileSaysSo) {
  // /proc/version exists, but nothing can be created beside it.
  const std::string message = test::error_of([] { check_output_path("/proc/version"); });
  EXPECT_NE(message.find("cannot create output file: a new file in /proc: "), std::string::npos) << message;
}

TEST(CheckOutputs, OneFileAsTwoOutputsOrAsAnInputIsRefused) {
  test::TempDir dir;
  const auto input = dir.write("telemetry.csv", "t,airspeed,roll,pitch\n");
  std::filesystem::create_symlink(dir / "trace.csv", dir / "link.csv");
  const std::filesystem::path trace = dir / "trace.csv", report = dir / "report.json";
  using paths = std::vector<std::filesystem::path>;
  EXPECT_NO_THROW(check_outputs(paths{trace, report, {}}, paths{input}));
  const auto refused = [&](const paths& outputs, const paths& inputs, const std::string& expected) {
    const std::string message = test::error_of([&] { check_outputs(outputs, inputs); });
    EXPECT_NE(message.find(expected), std::string::npos) << message;
  };
  refused({trace, trace}, {}, "given as two outputs");
  refused({trace, dir.path() / "." / "trace.csv"}, {}, "given as two outputs");
  refused({trace, dir / "link.csv"}, {}, "given as two outputs");  // a link to the other output
  refused({dir.path() / "sub" / ".." / "telemetry.csv"}, {input}, "is an input of this run");
  EXPECT_EQ(test::read_text(input), "t,airspeed,roll,pitch\n");
}

}  // namespace
}  // namespace evalt
