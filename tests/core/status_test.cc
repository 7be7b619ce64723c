#include "peeploc/core/status.h"

#include <gtest/gtest.h>

namespace peeploc {
namespace {

TEST(MakeError, CarriesEveryPartAndToStringLeavesOutTheUnknownOnes) {
  const Error e = MakeError("must be >= 0, got -3", "radio.noise.sigma_ns", "A.yaml", 14, 9);
  EXPECT_EQ(e.file, "A.yaml");
  EXPECT_EQ(e.line, 14);
  EXPECT_EQ(e.column, 9);
  EXPECT_EQ(e.key, "radio.noise.sigma_ns");
  EXPECT_EQ(e.message, "must be >= 0, got -3");
  EXPECT_EQ(e.ToString(), "A.yaml:14:9: radio.noise.sigma_ns: must be >= 0, got -3");
  EXPECT_EQ(MakeError("bad", "k", "f.csv", 7).ToString(), "f.csv:7: k: bad");
  EXPECT_EQ(MakeError("bad", "", "f.csv").ToString(), "f.csv: bad");
  EXPECT_EQ(MakeError("bad", "k").ToString(), "k: bad");
  EXPECT_EQ(MakeError("bad").ToString(), "bad");
  // A column without a line is not shown (it would read as a line number).
  EXPECT_EQ(MakeError("bad", "", "f.csv", 0, 3).ToString(), "f.csv: bad");
}

}  // namespace
}  // namespace peeploc
