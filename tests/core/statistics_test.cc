#include "peeploc/core/statistics.h"

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

namespace peeploc {
namespace {

TEST(Median, OddEvenEmptyAndOrderFree) {
  EXPECT_EQ(Median({3.0}), 3.0);
  EXPECT_EQ(Median({5.0, 1.0, 3.0}), 3.0);
  EXPECT_EQ(Median({4.0, 1.0, 3.0, 2.0}), 2.5);
  EXPECT_EQ(Median({-1.0, 10.0}), 4.5);
  EXPECT_EQ(Median({7.0, 7.0, 1.0, 100.0}), 7.0);
  EXPECT_TRUE(std::isnan(Median({})));
  const std::vector<double> v = {9.0, 2.0, 8.0, 1.0, 7.0, 3.0};
  EXPECT_EQ(Median(v), 5.0);
  EXPECT_EQ(v, (std::vector<double>{9.0, 2.0, 8.0, 1.0, 7.0, 3.0}));  // the caller's copy kept
}

}  // namespace
}  // namespace peeploc
