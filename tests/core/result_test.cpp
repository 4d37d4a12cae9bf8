#include "kiln/core/result.h"

#include <gtest/gtest.h>

namespace kiln {
namespace {

Result<int> parse_positive(int v) {
  if (v <= 0) return bad_input("input.txt", "value must be positive");
  return v;
}

TEST(Result, HoldsAValueOrAnError) {
  auto good = parse_positive(3);
  ASSERT_TRUE(good.ok());
  EXPECT_EQ(*good, 3);
  auto bad = parse_positive(-1);
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().code, ErrorCode::bad_input);
  EXPECT_EQ(bad.error().message, "input.txt: value must be positive");
}

TEST(Result, VoidResult) {
  Result<void> ok;
  EXPECT_TRUE(ok.ok());
  Result<void> failed = Error{ErrorCode::io, "out.glb: cannot write"};
  EXPECT_FALSE(failed.ok());
  EXPECT_EQ(failed.error().code, ErrorCode::io);
}

TEST(Result, ExitCodesAreTheDocumentedOnes) {
  EXPECT_EQ(exit_code(ErrorCode::internal), 1);
  EXPECT_EQ(exit_code(ErrorCode::usage), 2);
  EXPECT_EQ(exit_code(ErrorCode::bad_input), 3);
  EXPECT_EQ(exit_code(ErrorCode::io), 1);
  EXPECT_EQ(exit_code(ErrorCode::cancelled), 130);
}

}  // namespace
}  // namespace kiln
