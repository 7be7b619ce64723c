// The two stages of a map-based estimator (docs/estimators.md):
//
//   crowd Observations [+ ApTruthView for the oracles] --MapBuilder--> ApMap
//   ApMap + the test points' readings                  --Locator-->    ClientFix per point
//
// Everything fitted on crowd rows belongs to the builder (Eq. 6's map, Eq. 7's
// per-AP slope, the device offsets); a locator sees the map and the test part
// of the observations only, never the truth. A registered pair (registry.h)
// runs as an ordinary Estimator (MakeStagedEstimator), so callers of
// Estimator::Run need not know about stages; `MAP:LOCATOR` composes any builder
// with any locator whose required model the map provides (ModelProvides).
// Estimators without an AP map (the fingerprint baselines) implement the single
// Estimator interface of estimator.h directly.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "peeploc/core/ap_map.h"
#include "peeploc/core/dataset.h"
#include "peeploc/core/status.h"
#include "peeploc/estimators/estimator.h"

namespace peeploc::est {

// The data an estimator or a stage reads, declared in the registry so that the
// pipeline decides applicability from declarations (UnmetDataNeed), not names.
enum DataNeed : uint32_t {
  kNeedApTruth = 1u << 0,       // every AP's true position and offset (/truth)
  kNeedCrowdRtt = 1u << 1,      // RTT readings in /crowd
  kNeedTestRtt = 1u << 2,       // RTT readings at the test points (/test)
  kNeedTrainingScans = 1u << 3, // /fingerprints, or crowd RSSI to label
  kNeedTestScans = 1u << 4,     // /test_scans, or RSSI in /test
  kNeedFtmRanges = 1u << 5,     // FTM ranges at the test points (/ftm)
  kNeedApReported = 1u << 6,    // self-reported AP positions (/ap_reported)
  kNeedCrowdRssi = 1u << 7,     // RSSI at finite estimated positions in /crowd
  kNeedTestRssi = 1u << 8,      // RSSI in /test
};
using DataNeeds = uint32_t;

// The first need (in the order of DataNeed) that `obs` and `truth` cannot feed,
// as a sentence for the user ("no FTM ranges at the test points (/ftm)"), or
// nullopt when every need is met. `truth` may be null (recorded data).
std::optional<std::string> UnmetDataNeed(DataNeeds needs, const Observations& obs,
                                         const Truth* truth);
// "crowd_rtt, test_rtt" (for listings).
std::string DescribeDataNeeds(DataNeeds needs);

// Crowd ranging rows grouped by AP (CSR): the builders' input when it does not
// come from an Observations (the map store's reservoirs). Device indices refer
// to device_names; the reference device is the lowest index present.
struct CrowdSamples {
  Rect bounds;                            // building outline
  std::vector<std::string> bssid;         // per AP
  std::vector<std::string> device_names;  // per device index
  std::vector<size_t> start;              // size bssid.size() + 1
  std::vector<double> x_m, y_m, rtt_ns, rssi_dbm;  // per sample, AP-major
  std::vector<int32_t> device;
  // Multi-floor buildings (issue 19, estimators/floor_fit.h): each sample's
  // phone floor (0 = ground, AP-major like x_m) and the floors' base heights
  // (/floors). Both empty, or fewer than two floors: a 2-D building. A builder
  // without floor support refuses samples of several floors.
  std::vector<int32_t> floor;
  std::vector<double> floor_base_z_m;
  // The mounting heights above the own floor (FloorObservations).
  double ap_height_m = kDefaultApHeightM;
  double phone_height_m = kDefaultPhoneHeightM;
  size_t size() const { return x_m.size(); }
};

// Groups obs.crowd by AP, keeping crowd row order within an AP. device_names
// covers every device index of the walks and the test points
// (DeviceModelName). Expects validated input (ValidateCrowd).
CrowdSamples GatherCrowdSamples(const Observations& obs);

// Column lengths and indices of the crowd part (crowd, walks, the outline).
Status ValidateCrowd(const Observations& obs);
// Column lengths and indices of the test part (test_points, test).
Status ValidateTestReadings(const Observations& obs);

class MapBuilder {
 public:
  virtual ~MapBuilder();
  // Registry name of the estimator it was created for, e.g. "peeploc".
  virtual std::string_view name() const = 0;
  // The ranging model of the maps it makes.
  virtual RangingModelKind model() const = 0;
  virtual bool needs_ap_truth() const { return false; }
  // `truth` is non-null exactly when needs_ap_truth(). Per-AP failures are
  // statuses in the map; malformed input is an Error.
  virtual Result<ApMap> Build(const Observations& obs, const ApTruthView* truth) const = 0;
  // The same fit from crowd samples alone (the map store). The default is an
  // error naming the builder: not every builder can work without Observations.
  virtual Result<ApMap> BuildFromCrowd(const CrowdSamples& crowd) const;
  // Build, and for builders that refine the crowd's walks with the map
  // (peeploc_joint) the refined walks in `*walks`; the default leaves it empty.
  virtual Result<ApMap> BuildRefiningWalks(const Observations& obs, const ApTruthView* truth,
                                           std::optional<RefinedWalks>* walks) const {
    (void)walks;
    return Build(obs, truth);
  }
};

class Locator {
 public:
  virtual ~Locator();
  virtual std::string_view name() const = 0;
  // The model a map must provide (ModelProvides) for this locator.
  virtual RangingModelKind required_model() const = 0;
  // One ClientFix per test point of `obs`, in index order. Map APs are matched
  // to obs.aps by index when the BSSIDs agree, else by BSSID (AlignMap).
  virtual Result<std::vector<ClientFix>> Locate(const ApMap& map, const Observations& obs) const = 0;
};

// The map's AP for each entry of `aps` (nullptr: not in the map).
std::vector<const MappedAp*> AlignMap(const ApMap& map, const ApDirectory& aps);

// Per device index of `obs` (walks, test points, device_names): the map's
// offset of that device model (by index when the names agree, else by name).
struct AlignedDeviceOffsets {
  std::vector<double> offset_ns;
  std::vector<uint8_t> known;
};
AlignedDeviceOffsets AlignDevices(const ApMap& map, const Observations& obs);

// A test point's readings of one AP combined by the median (or the mean), for
// locators that aggregate repeated readings (Eq. 8 uses one value per AP).
double AggregateReadings(std::vector<double>& values, bool median);

// EstimatorOutput::aps of a map (ApEstimate per AP; covariance when 3x3).
std::vector<ApEstimate> ApEstimatesOf(const ApMap& map);
// The inverse for one AP: an rtt_per_ap_slope MappedAp (3x3 covariance) of an
// estimate, for outputs without an ApMap (the results HDF5 writes every row
// through the ApMap field table).
MappedAp MappedApOf(const ApEstimate& estimate, std::string bssid);

// An Estimator that builds the map and then locates: what Registry::Create
// returns for a registered pair or a MAP:LOCATOR composition. Its output's
// `map` holds the ApMap; `note` is "<name>: r/m APs usable (...), f/p fixes
// (...)" plus the map's provenance.data.
std::unique_ptr<Estimator> MakeStagedEstimator(std::string name,
                                               std::unique_ptr<MapBuilder> builder,
                                               std::unique_ptr<Locator> locator);

}  // namespace peeploc::est
