// results.h5's /refined_walks (docs/results-schema.md, "Walks"): private to
// the analysis library, which alone sees HDF5 (through io).
#pragma once

#include <vector>

#include "peeploc/analysis/errors.h"
#include "peeploc/analysis/report.h"
#include "peeploc/core/status.h"
#include "peeploc/io/h5.h"

namespace peeploc::analysis {

// /refined_walks/<estimator> for every output with refined walks (none: no
// group). `errors` is aligned with `outputs` (ComputeRunErrors).
Status WriteRefinedWalks(io::H5Writer& w, const Dataset& dataset,
                         const std::vector<NamedOutput>& outputs,
                         const std::vector<EstimatorErrors>& errors);

}  // namespace peeploc::analysis
