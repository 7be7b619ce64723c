// Scenario overlays (`--overlay FILE`, docs/calibration.md): model-level keys
// merged over a scenario with the loader's types and checks, every bad overlay
// located at the overlay's own file:line:col.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "peeploc/sim/scenario_loader.h"

namespace peeploc::sim {
namespace {

const char* kBase =
    "name: base\n"
    "building:\n"
    "  length_m: 40\n"
    "  width_m: 20\n"
    "aps:\n"
    "  counts:\n"
    "    netgear_r6300v2: 4\n"
    "radio:\n"
    "  noise:\n"
    "    sigma_ns: 20\n"
    "    outlier_fraction: 0.02\n";

Scenario Base() {
  auto base = LoadScenarioText(kBase, "base.yaml");
  EXPECT_TRUE(base.ok()) << base.error().ToString();
  return base.value();
}

// The error of applying `overlay` (as over.yaml) to the base, or "ok".
std::string OverlayError(const std::string& overlay) {
  auto merged = ApplyOverlayText(Base(), overlay, "over.yaml");
  return merged.ok() ? "ok" : merged.error().ToString();
}

TEST(ScenarioOverlay, MergesModelKeysAndKeepsTheRest) {
  const std::string overlay =
      "radio:\n"
      "  noise:\n"
      "    sigma_ns: 7.5\n"
      "  path_loss:\n"
      "    exponent: 2.6\n"
      "ap_models:\n"
      "  netgear_r6300v2:\n"
      "    tx_power_dbm: 17\n"
      "  rec_ap1:\n"
      "    proc_mean_ns: 50\n"
      "    proc_sigma_ns: 0\n"
      "    proc_min_ns: 0\n"
      "    proc_max_ns: 100\n";
  std::vector<std::string> written;
  auto merged = ApplyOverlayText(Base(), overlay, "over.yaml", &written);
  ASSERT_TRUE(merged.ok()) << merged.error().ToString();
  const Scenario& s = merged.value();
  EXPECT_EQ(s.radio.noise.sigma_ns, 7.5);
  EXPECT_EQ(s.radio.noise.outlier_fraction, 0.02);  // the base's sibling key stays
  EXPECT_EQ(s.radio.path_loss.exponent, 2.6);
  EXPECT_EQ(s.ap_models.at("netgear_r6300v2").tx_power_dbm, 17.0);
  // The other fields of a default model merged over, not reset.
  EXPECT_EQ(s.ap_models.at("netgear_r6300v2").proc_mean_ns, 10250.0);
  EXPECT_EQ(s.ap_models.at("rec_ap1").proc_mean_ns, 50.0);
  EXPECT_EQ(s.aps.counts.at("netgear_r6300v2"), 4);
  EXPECT_EQ(s.source_file, "base.yaml");
  // The merged text reloads to the same scenario (what /meta records).
  auto again = LoadScenarioText(s.text, "again.yaml");
  ASSERT_TRUE(again.ok()) << again.error().ToString();
  EXPECT_EQ(again->radio.noise.sigma_ns, 7.5);
  EXPECT_EQ(again->ap_models.at("netgear_r6300v2").tx_power_dbm, 17.0);
  EXPECT_NE(std::find(written.begin(), written.end(), "radio.noise.sigma_ns"), written.end());
  // A second overlay wins where both set a key.
  auto twice = ApplyOverlayText(s, "radio:\n  noise:\n    sigma_ns: 3\n", "second.yaml");
  ASSERT_TRUE(twice.ok()) << twice.error().ToString();
  EXPECT_EQ(twice->radio.noise.sigma_ns, 3.0);
  EXPECT_EQ(twice->radio.path_loss.exponent, 2.6);
}

TEST(ScenarioOverlay, BadOverlaysNameTheOverlaysFileLineAndColumn) {
  EXPECT_EQ(OverlayError("radio:\n  noise:\n    sigma_nz: 3\n"),
            "over.yaml:3:5: radio.noise.sigma_nz: unknown key; valid keys: outlier_fraction, "
            "outlier_scale_ns, sigma_ns");
  EXPECT_EQ(OverlayError("radio:\n  noise:\n    sigma_ns: fast\n"),
            "over.yaml:3:15: radio.noise.sigma_ns: expected a number, got \"fast\"");
  EXPECT_EQ(OverlayError("radio:\n  noise:\n    sigma_ns: -3\n"),
            "over.yaml:3:15: radio.noise.sigma_ns: must be >= 0, got -3");
  EXPECT_EQ(OverlayError("ap_models:\n  netgear_r6300v2:\n    tx_power: 3\n"),
            "over.yaml:3:5: ap_models.netgear_r6300v2.tx_power: unknown key; valid keys: "
            "proc_jitter_ns, proc_max_ns, proc_mean_ns, proc_min_ns, proc_sigma_ns, range_offset_m, "
            "range_slope, tx_power_dbm");
  EXPECT_EQ(OverlayError("building:\n  length_m: 3\n"),
            "over.yaml:1:1: building: not a model-level key; an overlay may set only ap_models, "
            "client_models, materials, radio");
  EXPECT_EQ(OverlayError("radio: 3\n"), "over.yaml:1:8: radio: expected a mapping, got \"3\"");
  EXPECT_EQ(OverlayError("- radio\n"),
            "over.yaml:1:1: expected a mapping of ap_models, client_models, materials, radio at "
            "the top level, got a sequence of 1 item");
  EXPECT_EQ(OverlayError("radio: [1,\n"), OverlayError("radio: [1,\n"));  // deterministic
  EXPECT_EQ(OverlayError("radio: [1,\n").rfind("over.yaml:", 0), 0u);
}

TEST(ScenarioOverlay, MissingFileIsAnError) {
  auto merged = ApplyOverlayFiles(Base(), {"/nonexistent/over.yaml"});
  ASSERT_FALSE(merged.ok());
  EXPECT_EQ(merged.error().ToString(),
            "/nonexistent/over.yaml: cannot open overlay: No such file or directory");
}

}  // namespace
}  // namespace peeploc::sim
