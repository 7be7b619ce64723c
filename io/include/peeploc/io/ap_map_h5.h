// An ApMap's per-AP fields as HDF5 columns, driven by the one field table
// (core/ap_map_fields.h): the results HDF5's /estimators/<name>/aps
// (docs/results-schema.md) writes and reads its map through these.
#pragma once

#include <span>
#include <string>
#include <vector>

#include "peeploc/core/ap_map.h"
#include "peeploc/core/status.h"
#include "peeploc/io/h5.h"

namespace peeploc::io {

// "0=converged,1=too_few_samples,...": the `names` attribute of every uint8
// status column (FitStatus codes).
std::string FitStatusCodeNames();

// One column per ApMapFields() entry under `group`, one row per AP: reals
// float64, integers int32, text strings; the status as the uint8 code column
// `status` (attribute `names`) plus the string column `status_name`.
Status WriteApMapColumns(H5Writer& w, const std::string& group, std::span<const MappedAp> aps);

// The rows back (index -1: the caller knows what the rows are aligned with).
// A missing required column, a column of another length than the first or a
// value a field refuses (an unknown model name) is an error naming the column
// (and row); an optional field's missing column reads as 0.
Result<std::vector<MappedAp>> ReadApMapColumns(const H5Reader& r, const std::string& group);

}  // namespace peeploc::io
