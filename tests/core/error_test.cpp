#include "evalt/core/error.hpp"

#include <gtest/gtest.h>

#include <string>

namespace evalt {
namespace {

TEST(InputError, NamesTheSourceAndWhere) {
  EXPECT_STREQ(InputError("a.csv", InputError::Unit::line, 3, "bad x").what(), "a.csv:3: bad x");
  EXPECT_STREQ(InputError("b.aedat4", InputError::Unit::byte, 14, "damaged").what(), "b.aedat4: byte 14: damaged");
  EXPECT_STREQ(InputError("c.yaml", "missing key 'fx'").what(), "c.yaml: missing key 'fx'");
  const InputError at("d.yaml", 4, 7, "key 'fx' must be a number");
  EXPECT_STREQ(at.what(), "d.yaml:4:7: key 'fx' must be a number");
  EXPECT_EQ(at.position(), 4);
  EXPECT_EQ(at.column(), 7);
  EXPECT_EQ(at.unit(), InputError::Unit::line);
}

TEST(InputError, ANulByteFromTheFileDoesNotCutTheMessageShort) {
  const InputError e("d.csv", InputError::Unit::line, 1, std::string("bad header 'U\0g': expected t,x,y,p", 34));
  EXPECT_STREQ(e.what(), "d.csv:1: bad header 'U\\x00g': expected t,x,y,p");
}

}  // namespace
}  // namespace evalt
