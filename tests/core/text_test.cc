#include "peeploc/core/text.h"

#include <cmath>
#include <cstdlib>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace peeploc {
namespace {

TEST(FormatNumber, ShortestTextThatReadsBackExactly) {
  EXPECT_EQ(FormatNumber(0.1), "0.1");
  EXPECT_EQ(FormatNumber(2.5), "2.5");
  EXPECT_EQ(FormatNumber(-3.0), "-3");
  EXPECT_EQ(FormatNumber(1e-7), "1e-07");
  EXPECT_EQ(FormatNumber(1e7), "1e+07");
  EXPECT_EQ(FormatNumber(123456.0), "123456");
  EXPECT_EQ(FormatNumber(0.1 + 0.2), "0.30000000000000004");
  EXPECT_EQ(FormatNumber(std::nan("")), "nan");
  EXPECT_EQ(FormatNumber(std::numeric_limits<double>::infinity()), "inf");
  EXPECT_EQ(FormatNumber(-std::numeric_limits<double>::infinity()), "-inf");
  for (double v : {1.0 / 3.0, 299792458.0, 6.02214076e23, 4.9e-324}) {
    EXPECT_EQ(std::strtod(FormatNumber(v).c_str(), nullptr), v) << FormatNumber(v);
  }
}

TEST(QuoteValue, ShortValuesWholeLongOnesCutWithTheirLength) {
  EXPECT_EQ(QuoteValue("abc"), "\"abc\"");
  EXPECT_EQ(QuoteValue("abc", '\''), "'abc'");
  EXPECT_EQ(QuoteValue(""), "\"\"");
  const std::string eighty(80, 'a');
  EXPECT_EQ(QuoteValue(eighty), "\"" + eighty + "\"");
  const std::string big(2 * 1024 * 1024, 'x');
  const std::string shown = QuoteValue(big);
  EXPECT_EQ(shown, "\"" + std::string(77, 'x') + "...\" (2097152 bytes)");
  EXPECT_LE(shown.size(), 100u);
  EXPECT_EQ(QuoteValue(std::string(81, 'b')), "\"" + std::string(77, 'b') + "...\" (81 bytes)");
}

TEST(QuoteValue, ControlBytesAreEscapedAndUtf8IsNotSplit) {
  EXPECT_EQ(QuoteValue(std::string("a\0b", 3)), "\"a\\x00b\"");
  EXPECT_EQ(QuoteValue("a\tb\r\x1b"), "\"a\\x09b\\x0D\\x1B\"");
  // 76 ASCII bytes, then U+00E9 (2 bytes) across the 77-byte cut: cut before it.
  const std::string text = std::string(76, 'a') + "\xC3\xA9" + std::string(10, 'z');
  EXPECT_EQ(QuoteValue(text), "\"" + std::string(76, 'a') + "...\" (88 bytes)");
}

TEST(SplitList, EveryPieceKeptEmptyOnesToo) {
  EXPECT_EQ(SplitList("a,b,c"), (std::vector<std::string>{"a", "b", "c"}));
  EXPECT_EQ(SplitList("a,,b,"), (std::vector<std::string>{"a", "", "b", ""}));
  EXPECT_EQ(SplitList(""), (std::vector<std::string>{""}));
  EXPECT_EQ(SplitList(" x ;y", ';'), (std::vector<std::string>{" x ", "y"}));
}

TEST(ParseBssid, SixHexOctetsOnly) {
  uint8_t o[6] = {9, 9, 9, 9, 9, 9};
  ASSERT_TRUE(ParseBssid("02:1a:FF:00:7b:c3", o));
  EXPECT_EQ(o[0], 0x02);
  EXPECT_EQ(o[1], 0x1a);
  EXPECT_EQ(o[2], 0xff);
  EXPECT_EQ(o[3], 0x00);
  EXPECT_EQ(o[4], 0x7b);
  EXPECT_EQ(o[5], 0xc3);
  for (const char* bad : {"", "02:1a:ff:00:7b", "02:1a:ff:00:7b:c3:00", "02-1a-ff-00-7b-c3",
                          "2:1a:ff:00:7b:c3", "02:1a:ff:00:7b:cg", "02:1a:ff:00:7b:c3 ",
                          "+2:1a:ff:00:7b:c3"}) {
    uint8_t u[6] = {1, 2, 3, 4, 5, 6};
    EXPECT_FALSE(ParseBssid(bad, u)) << bad;
    EXPECT_EQ(u[0], 1) << bad;  // untouched
    EXPECT_EQ(u[5], 6) << bad;
  }
}

}  // namespace
}  // namespace peeploc
