// The statistics blocks (blocks.h).
#include "peeploc/eval/blocks.h"

namespace peeploc::eval {

const std::array<StatBlock, kNumStatBlocks>& StatBlocks() {
  static const std::array<StatBlock, kNumStatBlocks> kBlocks = {{
      {"client", false, [](const analysis::EstimatorErrors&) { return true; },
       &analysis::ClientStats},
      {"ap", true, [](const analysis::EstimatorErrors& e) { return e.maps_aps; },
       &analysis::ApStats},
  }};
  return kBlocks;
}

BlockStats ComputeBlockStats(const analysis::EstimatorErrors& errors, bool has_truth) {
  BlockStats out;
  for (size_t b = 0; b < kNumStatBlocks; ++b) out[b] = StatBlocks()[b].stats(errors, has_truth);
  return out;
}

}  // namespace peeploc::eval
