#include "evalt/core/enum_names.hpp"

#include <gtest/gtest.h>

namespace evalt {
namespace {

enum class Colour { red, green, blue };
constexpr EnumName<Colour> colour_names[] = {{Colour::red, "red"}, {Colour::green, "green"}};

TEST(EnumNames, OneTableServesBothDirections) {
  static_assert(enum_name(colour_names, Colour::green) == "green");
  EXPECT_EQ(enum_name(colour_names, Colour::blue), "?");  // not in the table
  EXPECT_EQ(parse_enum(colour_names, "red", "colour"), Colour::red);
  try {
    parse_enum(colour_names, "mauve", "colour");
    ADD_FAILURE() << "accepted mauve";
  } catch (const ConfigError& e) {
    EXPECT_STREQ(e.what(), "unknown colour 'mauve' (red, green)");
  }
}

}  // namespace
}  // namespace evalt
