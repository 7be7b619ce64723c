#include "peeploc/core/statistics.h"

#include <algorithm>
#include <cstddef>
#include <limits>

namespace peeploc {

double Median(std::vector<double> values) {
  const size_t n = values.size();
  if (n == 0) return std::numeric_limits<double>::quiet_NaN();
  const size_t mid = n / 2;
  const auto mid_it = values.begin() + static_cast<std::ptrdiff_t>(mid);
  std::nth_element(values.begin(), mid_it, values.end());
  const double hi = *mid_it;
  if (n % 2 == 1) return hi;
  // After nth_element the lower middle is the largest of the first half.
  const double lo = *std::max_element(values.begin(), mid_it);
  return 0.5 * (lo + hi);
}

}  // namespace peeploc
