// `peeploc check`: the accuracy regression gate (peeploc/eval/gate.h,
// docs/accuracy-gate.md); the gate itself lives in the eval library.
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <optional>

#include "commands.h"
#include "peeploc/app/pipeline.h"
#include "peeploc/eval/gate.h"

#ifndef PEEPLOC_SOURCE_DIR
#define PEEPLOC_SOURCE_DIR "."
#endif

namespace peeploc::app {
namespace {

namespace gate = eval::gate;

std::string DefaultPath(const std::string& relative) {
  if (std::filesystem::exists(relative)) return relative;
  return std::string(PEEPLOC_SOURCE_DIR) + "/" + relative;
}

CommandSpec CheckSpec() {
  return {
      "check",
      "accuracy regression gate: paper scenarios at fixed seeds against a baseline",
      "[--baseline FILE] [--update-baseline] [--seeds LIST] [--json] [--all]",
      "Simulates the paper floorplans (scenarios/paper) at fixed seeds, runs every\n"
      "registered estimator with its defaults and compares every statistic (count,\n"
      "discarded/unresolved, mean, median, std, P75, P90, P95, RMSE, max of the\n"
      "client and AP errors; per floorplan and pooled) with the baseline file.\n"
      "Prints the statistics that moved (old, new, delta, tolerance, verdict) and\n"
      "exits 1 when any moved beyond its tolerance: worse (REGRESSED) or better\n"
      "(IMPROVED: the baseline must be updated on purpose), or when statistics\n"
      "are MISSING from the baseline. Statistics NEW to the baseline (a block or\n"
      "estimator added since) are listed and not gated until --update-baseline\n"
      "records them. Tolerances and the policy for --update-baseline:\n"
      "docs/accuracy-gate.md. Exit 0 pass, 1 fail, 2 bad input.\n"
      "Seeds and floorplans default to those recorded in the baseline.",
      {},
      {{"baseline", 'b', "FILE", "baseline file (default bench/accuracy/baseline.csv)"},
       {"update-baseline", 0, "",
        "measure and rewrite the baseline (a reviewed, deliberate change only)"},
       {"seeds", 0, "LIST", "comma-separated seeds (default: the baseline's, else 1,2,3)"},
       {"floorplans", 'f', "LIST", "floorplans (default: the baseline's, else A,B,C,D1,D2)"},
       {"scenarios", 0, "DIR", "directory with the floorplan YAMLs (default scenarios/paper)"},
       {"threads", 'j', "N", "runs in parallel (default: all cores; results do not depend on it)"},
       {"json", 0, "", "print the 'peeploc-check/1' JSON document instead of the table"},
       {"all", 'a', "", "list every statistic, also the unchanged ones"}}};
}

int RunCheck(const ParsedArgs& args) {
  const std::string baseline_path =
      args.Get("baseline").value_or(DefaultPath("bench/accuracy/baseline.csv"));
  const bool update = args.Has("update-baseline");
  std::optional<gate::Baseline> old;
  if (std::filesystem::exists(baseline_path)) {
    auto b = gate::ReadBaselineFile(baseline_path);
    if (!b.ok()) return FailCommand("check", b.error(), 2);
    old = std::move(b).value();
  } else if (!update) {
    Error e;
    e.file = baseline_path;
    e.message = "no baseline file (create it on purpose with --update-baseline)";
    return FailCommand("check", e, 2);
  }

  gate::GateOptions options;
  options.scenario_dir = args.Get("scenarios").value_or(DefaultPath("scenarios/paper"));
  if (old) {
    options.seeds = old->seeds;
    options.floorplans = old->floorplans;
  }
  if (auto list = args.Get("seeds")) {
    auto items = SplitList("seeds", *list);
    if (!items.ok()) return FailCommand("check", items.error(), 2);
    options.seeds.clear();
    for (const auto& item : items.value()) {
      auto v = ParseUnsigned("seeds", item);
      if (!v.ok()) return FailCommand("check", v.error(), 2);
      options.seeds.push_back(v.value());
    }
  }
  if (auto list = args.Get("floorplans")) {
    auto items = SplitList("floorplans", *list);
    if (!items.ok()) return FailCommand("check", items.error(), 2);
    options.floorplans = items.value();
  }
  if (old && !update && (options.seeds != old->seeds || options.floorplans != old->floorplans)) {
    Error e;
    e.file = baseline_path;
    e.message = "the baseline was measured at other seeds or floorplans than requested; "
                "compare at the baseline's (leave out --seeds/--floorplans) or update it on purpose";
    return FailCommand("check", e, 2);
  }
  auto threads =
      ParseThreadsOption(args, static_cast<int>(std::max(1L, sysconf(_SC_NPROCESSORS_ONLN))));
  if (!threads.ok()) return FailCommand("check", threads.error(), 2);
  options.threads = threads.value();

  auto current = gate::Measure(BuiltinRegistry(), options);
  if (!current.ok()) return FailCommand("check", current.error(), 1);
  const gate::GateResult result =
      old ? gate::Compare(*old, current.value()) : gate::Compare(gate::Baseline{}, current.value());

  if (update) {
    if (auto s = gate::WriteBaselineFile(baseline_path, current.value()); !s.ok())
      return FailCommand("check", s.error(), 1);
    // Against the old baseline, what this update records (nothing to compare
    // when the file is new).
    if (old) std::fputs(gate::GateTable(result, args.Has("all")).c_str(), stdout);
    std::printf("baseline written: %s (%zu statistics); review its diff before committing\n",
                baseline_path.c_str(), current->values.size());
    return 0;
  }
  if (args.Has("json")) {
    std::fputs(gate::GateJson(result, current.value(), baseline_path).c_str(), stdout);
    std::fputc('\n', stdout);
  } else {
    std::fputs(gate::GateTable(result, args.Has("all")).c_str(), stdout);
    if (!result.passed()) {
      std::puts(result.regressed + result.missing > 0
                    ? "accuracy gate FAILED: fix the regression (docs/accuracy-gate.md)"
                    : "accuracy gate FAILED: statistics changed beyond tolerance; if the change is "
                      "deliberate and reviewed, run `peeploc check --update-baseline`");
    }
  }
  return result.passed() ? 0 : 1;
}

}  // namespace

void AddCheckCommands(const AddCommand& add) { add(CheckSpec(), RunCheck); }

}  // namespace peeploc::app
