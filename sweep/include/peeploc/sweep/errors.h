// Per-point errors kept by `peeploc sweep --keep-errors` (docs/sweeps.md, "sweep.h5"),
// so pooled CDFs and intervals over a sweep can be drawn from sweep.h5 alone.
//
// A run keeps, per estimator row and statistics block (eval::StatBlocks() order:
// client, ap), the planar errors its statistics were computed from: one per fixed
// test point / resolved AP, in the estimator's row order (analysis::EstimatorErrors).
// They travel with the run: in its part file (an `errors` section before the end
// marker, doubles as C99 hex floats, so --resume and MPI ranks keep them exactly),
// and in sweep.h5 as the table /errors (run int64, estimator string, block string,
// error_m float64 m), ordered by run, estimator row, block, then point. Without
// --keep-errors nothing of this is written: the files stay byte for byte as before.
#pragma once

#include <istream>
#include <span>
#include <string>
#include <vector>

#include "peeploc/analysis/report.h"
#include "peeploc/core/status.h"
#include "peeploc/io/h5.h"
#include "peeploc/sweep/table.h"

namespace peeploc::sweep {

// Copies the per-point errors of an evaluated run into `run` (its rows must be the
// estimators of `errors`, in order) and sets has_errors.
void AttachErrors(RunResult& run, const analysis::RunErrors& errors);

// The part-file section: "errors" then one line per row and block,
// "<block> <n> <hex> ...". Appends nothing when the run keeps no errors.
void AppendErrorsText(const RunResult& run, std::string& out);
// Called with the line after the estimator rows: when it is "errors", reads the
// section into `run` and leaves the following line in `line`. Errors name `file`.
Status ParseErrorsText(std::istream& in, std::string& line, RunResult& run, const std::string& file);

// Writes /errors when the runs keep errors; all or none of them must (a merge of
// shards swept with and without --keep-errors is an error naming a run of each).
Status WriteErrorsGroup(io::H5Writer& w, const std::string& path, std::span<const RunResult> runs);
// Reads /errors back into `runs` (rows already read from /runs), when present.
Status ReadErrorsGroup(const io::H5Reader& r, std::vector<RunResult>& runs);

// With keep: every run must keep errors (a part resumed from a sweep without
// --keep-errors does not; the error says to rerun without --resume). Without keep:
// kept errors are dropped, so the file is the one a sweep without the option writes.
Status MatchKeptErrors(std::vector<RunResult>& runs, bool keep);

}  // namespace peeploc::sweep
