#include "evalt/core/atomic_file.hpp"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>
#include <thread>

#include <sys/stat.h>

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

}  // namespace
}  // namespace evalt
