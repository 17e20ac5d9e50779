#include "evalt/core/function_ref.hpp"

#include <gtest/gtest.h>

namespace evalt {
namespace {

int apply(FunctionRef<int(int)> f, int v) { return f(v); }

TEST(FunctionRef, CallsTheReferencedLambdaWithItsState) {
  int calls = 0;
  auto add = [&calls](int v) {
    ++calls;
    return v + 10;
  };
  EXPECT_EQ(apply(add, 5), 15);
  EXPECT_EQ(apply([](int v) { return v * 2; }, 4), 8);
  EXPECT_EQ(calls, 1);
}

}  // namespace
}  // namespace evalt
