#include "evalt/core/host_port.hpp"

#include <gtest/gtest.h>

namespace evalt {
namespace {

TEST(HostPort, APortIsOneToFiveDigitsUpTo65535) {
  EXPECT_EQ(parse_port("1"), 1);
  EXPECT_EQ(parse_port("14550"), 14550);
  EXPECT_EQ(parse_port("65535"), 65535);
  EXPECT_EQ(parse_port("00080"), 80);
  for (const char* bad : {"", "0", "65536", "99999", "123456", "+80", "-1", " 80", "80 ", "8o", "0x50"})
    EXPECT_FALSE(parse_port(bad)) << bad;
}

TEST(HostPort, SplitsAtTheLastColon) {
  const auto named = split_host_port("localhost:4040");
  ASSERT_TRUE(named);
  EXPECT_EQ(named->host, "localhost");
  EXPECT_EQ(named->port, 4040);
  const auto v6 = split_host_port("::1:7777");
  ASSERT_TRUE(v6);
  EXPECT_EQ(v6->host, "::1");
  EXPECT_EQ(v6->port, 7777);
  for (const char* bad : {"", "localhost", ":4040", "localhost:", "localhost:0", "host:port"})
    EXPECT_FALSE(split_host_port(bad)) << bad;
}

}  // namespace
}  // namespace evalt
