// Registration of the baselines with their parameters (docs/baselines.md gives
// the sources of the defaults). The ranging baselines are a map builder and a
// locator each (estimators/stages.h), paired under their names.
#include "internal.h"
#include "peeploc/core/status.h"

namespace peeploc::baselines {
namespace {

est::ParamSpec Num(std::string name, std::string unit, double def, double lo, double hi,
                   std::string help, bool integer = false) {
  est::ParamSpec s;
  s.name = std::move(name);
  s.unit = std::move(unit);
  s.help = std::move(help);
  s.default_value = def;
  s.min = lo;
  s.max = hi;
  s.integer = integer;
  return s;
}

est::ParamSpec Choice(std::string name, std::vector<std::string> choices, std::string def,
                      std::string help) {
  est::ParamSpec s;
  s.name = std::move(name);
  s.help = std::move(help);
  s.choices = std::move(choices);
  s.default_choice = std::move(def);
  return s;
}

void CheckOk(const Status& s) { PEEPLOC_CHECK(s.ok(), s.ok() ? "" : s.error().message); }

// The fingerprint baselines have no AP map: single-stage estimators.
void RegisterOrDie(est::Registry& r, std::string name, std::string help,
                   std::vector<est::ParamSpec> specs, est::EstimatorFactory factory) {
  CheckOk(r.Register(std::move(name), std::move(help), std::move(specs), std::move(factory),
                     est::kNeedTrainingScans | est::kNeedTestScans));
}

std::vector<est::ParamSpec> CommonFingerprintSpecs() {
  return {Num("crowd_window_s", "s", 1.0, 0.001, 3600,
              "without /fingerprints: crowd ACK RSSI of one walk in this window is one scan")};
}

std::vector<est::ParamSpec> XgbSpecs(bool forest) {
  auto v = CommonFingerprintSpecs();
  v.push_back(Num("strongest", "", 5, 1, 10000,
                  "features: RSSI of this many strongest APs (DumbLoc, paper Section 6.3)", true));
  v.push_back(Num("max_depth", "", forest ? 8 : 6, 1, 32, "tree depth", true));
  v.push_back(Num("min_child_weight", "", 1, 0, 1e6, "minimum hessian sum in a leaf"));
  v.push_back(Num("lambda", "", 1, 0, 1e6, "L2 regularisation of leaf weights"));
  v.push_back(Num("seed", "", 0, 0, 2147483647,
                  "random seed of the subsampling (own engine: with the run's seed)", true));
  v.push_back(Choice("engine", {"own", "xgboost"}, "own",
                     "tree learner: our exact greedy one (baselines/src/tree_learner.h) or "
                     "libxgboost's tree_method=exact"));
  if (forest) {
    v.push_back(Num("trees", "", 100, 1, 10000, "trees of the forest (num_parallel_tree)", true));
    v.push_back(Num("subsample", "", 0.8, 0.01, 1, "row fraction per tree"));
    v.push_back(Num("colsample_bynode", "", 0.8, 0.01, 1,
                    "feature fraction per split (exact method: drawn once per tree level)"));
  } else {
    v.push_back(Num("rounds", "", 100, 1, 100000, "boosting rounds", true));
    v.push_back(Num("eta", "", 0.3, 0.0001, 1, "learning rate"));
    v.push_back(Num("subsample", "", 1.0, 0.01, 1, "row fraction per round"));
    v.push_back(Num("colsample_bynode", "", 1.0, 0.01, 1,
                    "feature fraction per split (exact method: drawn once per tree level)"));
  }
  return v;
}

Result<std::unique_ptr<est::Estimator>> MakeXgb(const std::string& name, bool forest,
                                                const est::ParamValues& v) {
  FingerprintConfig c;
  c.name = name;
  c.model = forest ? FingerprintConfig::Model::kRf : FingerprintConfig::Model::kXgb;
  c.crowd_window_s = v.Number("crowd_window_s");
  c.xgb.random_forest = forest;
  c.xgb.strongest = v.Int("strongest");
  c.xgb.max_depth = v.Int("max_depth");
  c.xgb.min_child_weight = v.Number("min_child_weight");
  c.xgb.lambda = v.Number("lambda");
  c.xgb.seed = static_cast<uint64_t>(v.Int("seed"));
  c.xgb.engine = v.Choice("engine") == "xgboost" ? TreeEngine::kXgboost : TreeEngine::kOwn;
  c.xgb.subsample = v.Number("subsample");
  c.xgb.colsample_bynode = v.Number("colsample_bynode");
  if (forest) {
    c.xgb.rounds = 1;
    c.xgb.parallel_trees = v.Int("trees");
    c.xgb.eta = 1.0;
  } else {
    c.xgb.rounds = v.Int("rounds");
    c.xgb.parallel_trees = 1;
    c.xgb.eta = v.Number("eta");
  }
  return std::unique_ptr<est::Estimator>(MakeFingerprintEstimator(std::move(c)));
}

std::vector<est::ParamSpec> MultilaterationSpecs() {
  return {Num("margin_m", "m", 0.0, 0.0, 1000.0,
              "expand the building outline by this much for the search boxes")};
}

// The ranging baselines' locator: FTM ranges (ftm) or ranges from RSSI.
est::LocatorFactory MultilaterationFactory(const std::string& name, bool ftm) {
  return [name, ftm](const est::ParamValues& v) {
    RangingBaselineConfig c;
    c.name = v.estimator.empty() ? name : v.estimator;
    c.ftm = ftm;
    c.margin_m = v.Number("margin_m");
    if (!ftm) c.max_range_m = v.Number("max_range_m");
    return Result<std::unique_ptr<est::Locator>>(MakeRangingBaselineLocator(c));
  };
}

}  // namespace

void RegisterBaselineEstimators(est::Registry& registry) {
  {
    auto specs = CommonFingerprintSpecs();
    specs.push_back(Num("k", "", 3, 1, 1000, "neighbours averaged (RADAR's k nearest in signal space)",
                        true));
    specs.push_back(Num("floor_dbm", "dBm", -100, -200, 0, "RSSI assigned to an AP not heard"));
    specs.push_back(Choice("weighting", {"inverse_distance", "uniform"}, "inverse_distance",
                           "neighbour weights: 1 / signal distance, or equal"));
    specs.push_back(Choice("representation", {"raw", "positive", "exponential", "powed"}, "raw",
                           "RSSI data representation (Torres-Sospedra et al. 2015); raw = dBm"));
    specs.push_back(Choice("distance", {"euclidean", "manhattan", "sorensen"}, "euclidean",
                           "signal-space distance (sorensen needs a non-raw representation)"));
    specs.push_back(Choice("floor_vote", {"weighted", "majority"}, "weighted",
                           "floor of a scan when the training has several floors: the k "
                           "neighbours' floors weighted as their positions, or one vote each"));
    RegisterOrDie(registry, "fingerprint_knn",
                  "RADAR-style weighted k-nearest-neighbour RSSI fingerprinting (baseline)",
                  std::move(specs),
                  [](const est::ParamValues& v) -> Result<std::unique_ptr<est::Estimator>> {
                    FingerprintConfig c;
                    c.name = "fingerprint_knn";
                    c.model = FingerprintConfig::Model::kKnn;
                    c.crowd_window_s = v.Number("crowd_window_s");
                    c.knn.k = v.Int("k");
                    c.knn.floor_dbm = v.Number("floor_dbm");
                    c.knn.inverse_distance = v.Choice("weighting") == "inverse_distance";
                    const std::string& r = v.Choice("representation");
                    c.knn.representation = r == "positive"      ? RssRepresentation::kPositive
                                           : r == "exponential" ? RssRepresentation::kExponential
                                           : r == "powed"       ? RssRepresentation::kPowed
                                                                : RssRepresentation::kRaw;
                    const std::string& dist = v.Choice("distance");
                    c.knn.distance = dist == "manhattan"  ? SignalDistance::kManhattan
                                     : dist == "sorensen" ? SignalDistance::kSorensen
                                                          : SignalDistance::kEuclidean;
                    c.knn.floor_vote = v.Choice("floor_vote") == "majority" ? FloorVote::kMajority
                                                                            : FloorVote::kWeighted;
                    if (c.knn.distance == SignalDistance::kSorensen &&
                        c.knn.representation == RssRepresentation::kRaw) {
                      Error e;
                      e.message = "fingerprint_knn: distance sorensen needs a non-negative "
                                  "representation (positive, exponential or powed)";
                      return e;
                    }
                    return std::unique_ptr<est::Estimator>(MakeFingerprintEstimator(std::move(c)));
                  });
  }
  RegisterOrDie(registry, "fingerprint_xgb",
                "DumbLoc: XGBoost regression of x and y on the 5 strongest APs' RSSI (baseline, "
                "paper Section 6.3)",
                XgbSpecs(false),
                [](const est::ParamValues& v) { return MakeXgb("fingerprint_xgb", false, v); });
  RegisterOrDie(registry, "fingerprint_rf",
                "DumbLoc: random forest (XGBoost parallel trees, one round) on the 5 strongest "
                "APs' RSSI (baseline)",
                XgbSpecs(true),
                [](const est::ParamValues& v) { return MakeXgb("fingerprint_rf", true, v); });
  // They classify the floor from multi-floor training (fingerprint_estimators.cc).
  for (const char* name : {"fingerprint_knn", "fingerprint_xgb", "fingerprint_rf"}) {
    CheckOk(registry.DeclareSupportsFloors(name));
  }
  // ftm_openlocate: self-reported positions + FTM multilateration.
  CheckOk(registry.RegisterBuilder(
      "ftm_openlocate", "APs at their self-reported (OpenLocate GPS) positions",
      {}, est::kNeedApReported, RangingModelKind::kPosition, [](const est::ParamValues& v) {
        RangingBaselineConfig c;
        c.name = v.estimator.empty() ? "ftm_openlocate" : v.estimator;
        c.ftm = true;
        return Result<std::unique_ptr<est::MapBuilder>>(MakeRangingBaselineBuilder(c));
      }));
  CheckOk(registry.RegisterLocator(
      "ftm_openlocate", "median FTM range per AP (Eq. 2), naive multilateration",
      MultilaterationSpecs(), est::kNeedFtmRanges, RangingModelKind::kPosition,
      MultilaterationFactory("ftm_openlocate", true)));
  CheckOk(registry.RegisterPair("ftm_openlocate",
                                "Fused Location Provider + OpenLocate: FTM ranges (Eq. 2) to "
                                "self-GPS-located APs, naive multilateration (baseline)",
                                "ftm_openlocate", "ftm_openlocate"));
  {
    auto specs = MultilaterationSpecs();
    specs.push_back(Num("min_samples", "", 10, 3, 1e9, "crowd samples needed to map an AP", true));
    specs.push_back(Num("exponent_min", "", 1.5, 0.5, 10, "lower clamp of the path-loss exponent"));
    specs.push_back(Num("exponent_max", "", 6.0, 0.5, 10, "upper clamp of the path-loss exponent"));
    specs.push_back(Num("grid_cell_m", "m", 1.0, 0.01, 1000, "finest cell of the coarse AP grid"));
    specs.push_back(Num("sample_bin_m", "m", 1.0, 0.0, 100,
                        "crowd samples of an AP averaged per square bin of this size before the "
                        "fit (0: every sample)"));
    CheckOk(registry.RegisterBuilder(
        "rss_ranging",
        "per AP a log-distance model and position fitted to the crowd's RSSI (grid search)",
        std::move(specs), est::kNeedCrowdRssi, RangingModelKind::kLogDistance,
        [](const est::ParamValues& v) -> Result<std::unique_ptr<est::MapBuilder>> {
          RangingBaselineConfig c;
          c.name = v.estimator.empty() ? "rss_ranging" : v.estimator;
          c.params = v.AsStrings();
          c.ftm = false;
          c.margin_m = v.Number("margin_m");
          c.min_samples = v.Int("min_samples");
          c.exponent_min = v.Number("exponent_min");
          c.exponent_max = v.Number("exponent_max");
          c.grid_cell_m = v.Number("grid_cell_m");
          c.sample_bin_m = v.Number("sample_bin_m");
          if (c.exponent_min > c.exponent_max) {
            Error e;
            e.message = c.name + ": exponent_min must be <= exponent_max";
            return e;
          }
          return MakeRangingBaselineBuilder(c);
        }));
    auto locate = MultilaterationSpecs();
    locate.push_back(Num("max_range_m", "m", 200, 1, 1e5, "ranges from RSSI are clamped to this"));
    CheckOk(registry.RegisterLocator(
        "rss_ranging", "ranges from the test point's mean RSSI, naive multilateration",
        std::move(locate), est::kNeedTestRssi, RangingModelKind::kLogDistance,
        MultilaterationFactory("rss_ranging", false)));
    CheckOk(registry.RegisterPair("rss_ranging",
                                  "RSS crowdsourcing: log-distance model and AP position fitted to "
                                  "the crowd's RSSI, ranges from RSSI, multilateration (baseline)",
                                  "rss_ranging", "rss_ranging"));
  }
}

}  // namespace peeploc::baselines
