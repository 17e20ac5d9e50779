#include "evalt/core/error.hpp"

#include <gtest/gtest.h>

#include <string>

namespace evalt {
namespace {

TEST(InputError, NamesTheSourceAndWhere) {
  EXPECT_STREQ(InputError("a.csv", InputError::Unit::line, 3, "bad x").what(), "a.csv:3: bad x");
  EXPECT_STREQ(InputError("b.aedat4", InputError::Unit::byte, 14, "damaged").what(), "b.aedat4: byte 14: damaged");
  EXPECT_STREQ(InputError("c.yaml", "missing key 'fx'").what(), "c.yaml: missing key 'fx'");
}

TEST(InputError, ANulByteFromTheFileDoesNotCutTheMessageShort) {
  const InputError e("d.csv", InputError::Unit::line, 1, std::string("bad header 'U\0g': expected t,x,y,p", 34));
  EXPECT_STREQ(e.what(), "d.csv:1: bad header 'U\\x00g': expected t,x,y,p");
}

}  // namespace
}  // namespace evalt
