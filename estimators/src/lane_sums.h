// Lane-wise accumulation of the vectorized passes over samples
// (ranging_fit.cc RobustLanes, nlos_fit.cc NlosLanes): sums held as the columns
// of an Eigen array of L lanes, reduced across lanes once per pass.
#pragma once

#include <array>

#include <Eigen/Core>

namespace peeploc::est::lanes {

// s.col(col + k) += wt * b_j * b_i over the lower triangle of b b^T, column by
// column (j = 0..M-1, i = j..M-1: (0,0), (1,0), ..., (M-1,0), (1,1), ...), the
// order of the passes' sum enums. Inlined and unrolled, so the passes run the
// same arithmetic as written out sum by sum (a factor 1, a lane of ones in b,
// folds away).
template <int M, typename S, typename A>
inline void AddLowerTriangle(S& s, int col, const A& wt, const std::array<A, M>& b) {
  for (int j = 0; j < M; ++j) {
    const A wj = wt * b[j];
    for (int i = j; i < M; ++i) s.col(col++) += wj * b[i];
  }
}

// s.col(col + k) += wt * b_k, k = 0..M-1.
template <int M, typename S, typename A>
inline void AddScaled(S& s, int col, const A& wt, const std::array<A, M>& b) {
  for (int k = 0; k < M; ++k) s.col(col + k) += wt * b[k];
}

}  // namespace peeploc::est::lanes
