// results.h5: one run's dataset plus every estimator's estimates, per-row
// errors, statistics and CDFs (DESIGN.md, Outputs; layout in
// docs/results-schema.md, section "results.h5").
//
//   /meta /world /aps /devices /walks /trajectory /test_points   (dataset groups,
//   /crowd /test                  docs/hdf5-schema.md; raw rows optional)
//   /truth/...                    when the dataset has truth
//   /estimators                   attrs schema "peeploc-results-h5", schema_version,
//                                 order, scenario, seed, has_truth,
//                                 test_points_discarded_lt3_aps, run_json
//   /estimators/<name>            attrs has_ap_map, note
//     aps        ap, x_m, y_m, offset_ns, slope_ns_per_m, cov_xx_m2, cov_xy_m2,
//                cov_xc_m_ns, cov_yy_m2, cov_yc_m_ns, cov_cc_ns2, samples,
//                status, status_name, error_m, crlb_m, bssid, model, ref_rssi_dbm,
//                path_loss_exponent; attrs model, estimated, builder, params,
//                data, bounds_m (the estimator's ApMap, core/ap_map.h)
//     fixes      point, x_m, y_m, aps_used, status, status_name, error_m, crlb_m
//     device_offsets  device, offset_ns, known, device_model
//     stats/client, stats/ap   attributes named as StatFields() ("unresolved"
//                              for "discarded" in stats/ap)
//     cdf/client, cdf/ap       error_m, probability
//
//   /crlb                         the run's Cramér-Rao bounds (docs/crlb.md), when
//                                 computed: attr basis; client (point, crlb_m),
//                                 aps (ap, crlb_m), grid (crlb_m; attrs x0_m,
//                                 y0_m, step_m, nx, ny, readings_per_ap; only
//                                 when the bounds have one)
//
// crlb_m (the bound of the row's test point / AP, the same in every
// estimator's group) is NaN where no bound was computed.
// error_m is NaN for unresolved APs, failed fixes and when there is no truth;
// the stats/ap and cdf/ap groups exist only for estimators that map APs.
// Written atomically (temporary file + rename): on error no file is left.
#pragma once

#include <string>
#include <vector>

#include "peeploc/analysis/errors.h"
#include "peeploc/core/ap_map.h"
#include "peeploc/core/dataset.h"
#include "peeploc/core/status.h"

namespace peeploc::analysis {

inline constexpr const char* kResultsH5SchemaName = "peeploc-results-h5";
// 2: the ApMap fields; 3: crlb_m, /crlb; 4: aps/noise_sigma_ns and excess_mean_ns
// (every field of core/ap_map_fields.h; a version 2-3 file reads them as 0);
// 5: aps/floor and z_m, multi-floor maps (older files read as 2-D: -1, 0), and
// on multi-floor runs stats/floors and the given_floor, error_3d, evaal blocks;
// 6: on multi-floor runs fixes/floor and z_m (the per-floor report figure).
inline constexpr int kResultsH5SchemaVersion = 6;

struct ResultsWriteOptions {
  // false (--no-measurements): leave out the raw /crowd and /test rows (and
  // their /truth tables), which dominate the size of big runs.
  bool include_measurements = true;
  // The run's Cramér-Rao bounds (eval/crlb.h): the crlb_m columns, /crlb and
  // the run_json's efficiency blocks; nullptr or empty: crlb_m is NaN, no /crlb.
  const CrlbBounds* crlb = nullptr;
  // The run's tracks (RunErrors::tracking, eval::EvaluateTracking): /tracks
  // (analysis/tracks_h5.h) and the run_json's `tracking` member; nullptr or
  // empty: neither.
  const std::vector<TrackingErrors>* tracking = nullptr;
};

Status WriteResults(const std::string& path, const Dataset& dataset,
                    const std::vector<NamedOutput>& outputs,
                    const ResultsWriteOptions& options = {});

// The ApMap an estimator's group holds (the reader of the /aps layout above),
// so that a later command can take a map from results.h5 as input. A file of
// schema version 1 lacks the ApMap fields: the error names the first missing
// column or attribute ("<file>: /estimators/peeploc/aps/bssid: missing ...").
Result<ApMap> ReadResultsMap(const std::string& path, const std::string& estimator);

}  // namespace peeploc::analysis
