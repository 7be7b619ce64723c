// Order statistics shared by the estimators, the baselines and the benches.
#pragma once

#include <vector>

namespace peeploc {

// The median of `values` (the mean of the two middle values for an even
// count); NaN for an empty vector. Takes a copy because it reorders it: pass
// std::move(v) when v is not needed afterwards.
double Median(std::vector<double> values);

}  // namespace peeploc
