// Provenance (core/provenance.h) as HDF5 attributes: the one writer and
// reader of the software_version, git_commit and command_line attributes that
// results.h5 (analysis/results_h5.h) and sweep.h5 (sweep/table.h) carry on
// their root (docs/hdf5-schema.md, "Provenance"). Readers of results ignore
// them, so files compare equal across builds once they are left out
// (tests/common/h5_content.h).
#pragma once

#include <string>

#include "peeploc/core/provenance.h"
#include "peeploc/core/status.h"
#include "peeploc/io/h5.h"

namespace peeploc::io {

// Sets the three attributes on `object_path`, in the order software_version,
// git_commit, command_line (a fixed order: equal inputs give equal bytes).
Status WriteProvenance(H5Writer& w, const std::string& object_path, const Provenance& provenance);

// Reads them back. A file written before provenance existed has none of the
// three: that reads as empty strings. One present without the others, or one
// of the wrong type, is an error naming the object and the attribute.
Result<Provenance> ReadProvenance(const H5Reader& r, const std::string& object_path);

}  // namespace peeploc::io
