// The estimator interface: what every localization method consumes and returns.
//
// An Estimator trains on the crowd (Observations::crowd, plus the walks and
// their trajectories) and then localizes every static test point from its
// readings (Observations::test). It sees `const Observations&` only; the one
// piece of ground truth it may ever receive is an ApTruthView, and only an
// estimator whose needs_ap_truth() is true receives one (the oracles, upper
// bounds in the spirit of Horn's assumption). Everyone else gets nullptr, so a
// real estimator cannot read the truth by accident (DESIGN.md, Data flow).
//
// Outcomes never contain NaN or infinity. An AP that could not be resolved or a
// test point that could not be fixed carries a FitStatus other than kConverged
// and its coordinates are set to 0 (see docs/estimators.md); consumers must
// look at the status before using a position.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "peeploc/core/ap_map.h"
#include "peeploc/core/dataset.h"
#include "peeploc/core/status.h"

namespace peeploc::est {

// FitStatus lives in core (core/ap_map.h) with the ApMap; these keep the
// estimators' spelling working.
using FitStatus = ::peeploc::FitStatus;
using ::peeploc::ToString;

// One AP of the map (paper Section 4.2: (x_j, y_j, c_j) and Section 4.3's
// alpha_j). Unresolved APs have x_m = y_m = offset_ns = 0, zero covariance and
// slope 2/c; their status says why.
struct ApEstimate {
  int32_t ap = 0;  // index into ApDirectory
  double x_m = 0.0;
  double y_m = 0.0;
  double offset_ns = 0.0;       // c_j, relative to the reference crowd device
  double slope_ns_per_m = 0.0;  // alpha_j of Eq. 7 (2/c for the naive models)
  // Covariance of (x_m, y_m, offset_ns), row-major; units m^2, m*ns, ns^2.
  // sigma^2 (J^T J)^-1 at the optimum with sigma^2 = RSS / (n - 3); zero for
  // values that were given (oracles) rather than estimated.
  std::array<double, 9> covariance{};
  int32_t samples = 0;  // usable crowd samples of this AP
  FitStatus status = FitStatus::kTooFewSamples;
  int32_t floor = -1;   // multi-floor maps: the AP's floor (0 = ground); -1: a 2-D map
};

// Position fix of one test point (paper Eq. 8). Failed fixes: x_m = y_m = 0.
struct ClientFix {
  int32_t point = 0;  // index into TestPointTable
  double x_m = 0.0;
  double y_m = 0.0;
  int32_t aps_used = 0;  // distinct usable APs in the fit
  FitStatus status = FitStatus::kTooFewAps;
  // Covariance of (x_m, y_m), row-major, m^2: sigma^2 (J^T J)^-1 at the fix
  // with sigma^2 = RSS / (n - 2) over the n APs used; zero when not fixed or
  // when the locator does not estimate it.
  std::array<double, 4> covariance{};
  // Multi-floor locators (estimators/floor_fit.h): the floor decided (0 =
  // ground) and the phone's height above the ground floor (m); -1 / 0 from a
  // 2-D locator.
  int32_t floor = -1;
  double z_m = 0.0;
};

// The crowd's walks as a map builder refined them (peeploc_joint, issue 16):
// the refined position of every Observations::trajectory row, aligned with it
// (rows it did not move keep the believed position).
struct RefinedWalks {
  std::vector<double> x_m, y_m;
};

struct EstimatorOutput {
  // True when `aps` holds estimates to be scored against the truth. Oracles set
  // it false: their `aps` echo the given true values (plus fitted slopes).
  bool has_ap_map = false;
  std::vector<ApEstimate> aps;   // one per ApDirectory entry, in index order
  std::vector<ClientFix> fixes;  // one per test point, in index order
  // Per client device model (index as in Observations::device_names): offset
  // relative to the reference crowd device (ReferenceCrowdDevice), in ns.
  // device_offset_known[d] == 0 means it could not be estimated (value 0).
  std::vector<double> device_offset_ns;
  std::vector<uint8_t> device_offset_known;
  std::string note;  // free-form summary for logs
  // The map itself, for estimators made of a map builder and a locator
  // (stages.h); `aps`, `has_ap_map` and the device offsets above are views of it.
  std::optional<ApMap> map;
  // Set by builders that refine the walks (MapBuilder::BuildRefiningWalks).
  std::optional<RefinedWalks> refined_walks;
};

// The only ground truth an estimator may see, built by MakeApTruthView.
// Offsets are what an ideal calibration would give: the AP's true processing
// delay plus the reference crowd device's offset (a measured RTT is 2d/c +
// t_proc + device offset, paper Eq. 1 and Section 1), and each device's offset
// relative to that reference device.
struct ApTruthView {
  std::vector<double> x_m, y_m;           // aligned with ApDirectory
  std::vector<double> offset_ns;          // t_proc_j + device_offset[ref]
  std::vector<double> device_offset_ns;   // device_offset[d] - device_offset[ref]
};

// The reference device of a data set: the lowest device index that appears in
// the crowd (through CrowdTable::walk -> WalkTable::device); 0 when the crowd is
// empty or malformed. Independent of row order and AP order.
int32_t ReferenceCrowdDevice(const Observations& obs);

// Builds the oracle's view of the truth. Errors when the truth's AP table does
// not match the AP directory.
Result<ApTruthView> MakeApTruthView(const Observations& obs, const Truth& truth);

class Estimator {
 public:
  virtual ~Estimator();
  // Registry name, e.g. "peeploc".
  virtual std::string_view name() const = 0;
  // Trains on the crowd and localizes every test point. `oracle` is non-null
  // exactly when needs_ap_truth() is true. Returns an Error for malformed input
  // (column lengths, indices out of range, oracle missing); per-AP and per-point
  // failures are statuses in the output, not errors.
  virtual Result<EstimatorOutput> Run(const Observations& obs,
                                      const ApTruthView* oracle) const = 0;
  virtual bool needs_ap_truth() const { return false; }

  // The parameter values it was created with, every declared one (defaults
  // filled in; numbers as FormatNumber writes them, ParamValues::AsStrings), for the provenance
  // of results (docs/results-schema.md). Set by Registry::Create; empty for an
  // estimator made otherwise.
  const std::map<std::string, std::string>& params() const { return params_; }

 private:
  friend class Registry;
  std::map<std::string, std::string> params_;
};

}  // namespace peeploc::est
