// Loading and validating scenario YAML (docs/scenarios.md is the key reference).
//
// Validation happens at load time, before any work: unknown keys, wrong types,
// missing required keys and out-of-range values are errors naming the file, line,
// column and key path, e.g. `A.yaml:14:9: radio.noise.sigma_ns: must be >= 0, got -3`.
// The whole file is checked; the error returned is the first in document order
// (type and shape errors first, then range and cross-field checks). None of these
// functions throws.
#pragma once

#include <string>
#include <vector>

#include "peeploc/core/status.h"
#include "peeploc/sim/scenario.h"

namespace peeploc::sim {

// Reads and validates the file at `path`. The error's `file` is `path` as given.
Result<Scenario> LoadScenarioFile(const std::string& path);

// Same, from text; `file_name` is used in messages.
Result<Scenario> LoadScenarioText(const std::string& text, const std::string& file_name);

// The `estimators:` section of the file at `path`: a file with only that
// section (`peeploc run --config`), or else a whole scenario (loaded and
// validated as such). Errors name the file, line, column and key.
Result<std::vector<EstimatorSpec>> LoadEstimatorsFile(const std::string& path);

// Cross-field checks on an already-typed scenario (also run by the loaders):
// e.g. AP models named in aps.counts exist, the outline is large enough for the
// corridor layout. Errors carry the key path (and no line when not from YAML).
Status ValidateScenario(const Scenario& scenario);

// One key of the schema, for documentation and `validate --keys`-style listings.
// Map entries are written with a placeholder: "materials.<name>.attenuation_db";
// list items with "[]": "aps.list[].x_m".
struct ScenarioKeyInfo {
  std::string path;
  std::string type;   // "number", "integer", "uint64", "string", "enum", "list", "mapping", "[x, y]"
  std::string valid;  // valid range or values, e.g. ">= 0", "[1, 8]", "generated | explicit"
  bool required = false;
};
std::vector<ScenarioKeyInfo> ScenarioKeys();

// Overlays (`--overlay FILE`, docs/calibration.md): a YAML file of model-level
// parameters only (top-level `radio`, `materials`, `ap_models`,
// `client_models`, e.g. what `peeploc calibrate` writes), merged over a loaded
// scenario key by key. The overlay is read with the loader's types and checks;
// its errors name the overlay's file, line, column and key path. The result's
// `text` is the merged YAML (what a dataset's /meta then records). With
// `written_keys`, the key paths the overlay writes are appended to it.
Result<Scenario> ApplyOverlayText(const Scenario& base, const std::string& text,
                                  const std::string& file_name,
                                  std::vector<std::string>* written_keys = nullptr);
// The files in order (a later one wins where two set one key).
Result<Scenario> ApplyOverlayFiles(Scenario scenario, const std::vector<std::string>& paths,
                                   std::vector<std::string>* written_keys = nullptr);
// LoadScenarioFile(path), then ApplyOverlayFiles(overlays).
Result<Scenario> LoadScenarioFileWithOverlays(const std::string& path,
                                              const std::vector<std::string>& overlays);

}  // namespace peeploc::sim
