// The statistics blocks (blocks.h).
#include "peeploc/eval/blocks.h"

namespace peeploc::eval {

BlockStats ComputeBlockStats(const analysis::EstimatorErrors& errors, bool has_truth) {
  BlockStats out;
  for (size_t b = 0; b < kNumStatBlocks; ++b) out[b] = StatBlocks()[b].stats(errors, has_truth);
  return out;
}

}  // namespace peeploc::eval
