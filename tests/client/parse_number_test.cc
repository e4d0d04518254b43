// The command line's number parser: whole argument, no blanks, in range, finite.

#include "client/parse_number.h"

#include <cstdint>
#include <limits>

#include <gtest/gtest.h>

namespace roomcat::client {
namespace {

TEST(ParseNumberTest, AcceptsAWholeNumber) {
  int i = 0;
  EXPECT_TRUE(ParseNumber("42", &i));
  EXPECT_EQ(i, 42);
  EXPECT_TRUE(ParseNumber("-7", &i));
  EXPECT_EQ(i, -7);
  double d = 0;
  EXPECT_TRUE(ParseNumber("0.88", &d));
  EXPECT_DOUBLE_EQ(d, 0.88);
  EXPECT_TRUE(ParseNumber("1e-3", &d));
  EXPECT_DOUBLE_EQ(d, 1e-3);
}

TEST(ParseNumberTest, RefusesTrailingOrLeadingTextAndBlanksForBothKinds) {
  int i = 0;
  double d = 0;
  for (const char* bad : {"", "12x", " 3", "3 ", "\t3", "x", "+"}) {
    EXPECT_FALSE(ParseNumber(bad, &i)) << "int: '" << bad << "'";
    EXPECT_FALSE(ParseNumber(bad, &d)) << "double: '" << bad << "'";
  }
}

TEST(ParseNumberTest, RefusesOutOfRangeAndNonFiniteValues) {
  int32_t i = 0;
  EXPECT_FALSE(ParseNumber("2147483648", &i));
  EXPECT_TRUE(ParseNumber("2147483647", &i));
  EXPECT_EQ(i, std::numeric_limits<int32_t>::max());
  uint32_t u = 0;
  EXPECT_FALSE(ParseNumber("-1", &u));
  double d = 0;
  EXPECT_FALSE(ParseNumber("inf", &d));
  EXPECT_FALSE(ParseNumber("nan", &d));
  EXPECT_FALSE(ParseNumber("1e999", &d));
}

}  // namespace
}  // namespace roomcat::client
