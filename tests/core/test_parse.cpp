// roadwork/parse.h: the whole text is the number, or it is refused.
#include <gtest/gtest.h>

#include <roadwork/parse.h>

using roadwork::parse_integer;
using roadwork::parse_number;

TEST(Parse, NumbersWrittenInFull) {
  double x = -1;
  EXPECT_TRUE(parse_number("12", &x));
  EXPECT_EQ(x, 12.0);
  EXPECT_TRUE(parse_number("-0.5", &x));
  EXPECT_EQ(x, -0.5);
  EXPECT_TRUE(parse_number("1e3", &x));
  EXPECT_EQ(x, 1000.0);
  x = 7;
  for (const char* bad : {"", " 1", "1 ", "1x", "abc", "nan", "NaN", "inf", "-inf", "1e999", "0x"}) {
    EXPECT_FALSE(parse_number(bad, &x)) << "'" << bad << "'";
    EXPECT_EQ(x, 7.0) << "a refused text leaves the value alone";
  }
}

TEST(Parse, IntegersWrittenInFull) {
  long long n = -1;
  EXPECT_TRUE(parse_integer("42", &n));
  EXPECT_EQ(n, 42);
  EXPECT_TRUE(parse_integer("-3", &n));
  EXPECT_EQ(n, -3);
  n = 9;
  for (const char* bad : {"", " 4", "4 ", "8x", "1.5", "1e3", "99999999999999999999"}) {
    EXPECT_FALSE(parse_integer(bad, &n)) << "'" << bad << "'";
    EXPECT_EQ(n, 9);
  }
}
