#include "evalt/core/atomic_file.hpp"

#include <gtest/gtest.h>

#include <stdexcept>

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

}  // namespace
}  // namespace evalt
