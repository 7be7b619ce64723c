// Running a sweep: (point x replicate) runs in parallel (OpenMP), each run
// committed durably as a small part file in `<output>.parts/` (written to a
// temporary name, fsync'ed, renamed, directory fsync'ed: HDF5 1.10 is not
// crash-safe, so nothing is appended to the final file), so that `--resume`
// after a crash or kill skips the finished runs. Results depend only on the
// plan: a run's seed is RunSeed(base seed, point, replicate), every run
// simulates single-threaded, and results are put in run order.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "peeploc/core/status.h"
#include "peeploc/estimators/registry.h"
#include "peeploc/sweep/spec.h"
#include "peeploc/sweep/table.h"

namespace peeploc::sweep {

// Simulates point `PointOf(run)` with RunSeed(...), runs the estimators and
// reduces every estimator to its client and AP statistics.
Result<RunResult> RunOne(const SweepPlan& plan, const est::Registry& registry, int64_t run);

// Configures the estimators of every point (before any work), so a bad name or
// parameter fails at once.
Status CheckEstimators(const SweepPlan& plan, const est::Registry& registry);

// The runs of shard `index` of `count`: run % count == index (deterministic,
// interleaved so that shards get a similar mix of points).
std::vector<int64_t> ShardRuns(const SweepPlan& plan, int64_t index, int64_t count);

std::string PartsDir(const std::string& output_path);  // output_path + ".parts"
std::string PartPath(const std::string& parts_dir, int64_t run);

// Reads the finished runs of `runs` from the parts directory (missing ones are
// skipped; a part of another sweep is an error).
Result<std::vector<RunResult>> ReadParts(const SweepPlan& plan, const std::string& parts_dir,
                                         const std::vector<int64_t>& runs);

// Writes one part durably (temporary name, fsync, rename, directory fsync).
Status WritePart(const std::string& parts_dir, const RunResult& run, const std::string& fingerprint);

struct RunnerOptions {
  int threads = 1;
  bool keep_errors = false;  // keep every run's per-point errors (errors.h)
  // Called after each finished run (serialized; from worker threads).
  std::function<void(int64_t done, int64_t total)> progress;
};

// Runs `todo` (run indices) on `threads` threads. Each thread takes the next
// task from `next` (returns an index into `todo`, or >= todo.size() when there
// is none; nullptr: a local atomic counter), writes its part, and the result is
// returned in the order the runs were finished. A failed run stops the others
// from starting and its error is returned; finished parts stay for --resume.
Result<std::vector<RunResult>> RunTasks(const SweepPlan& plan, const est::Registry& registry,
                                        const std::string& parts_dir, const std::vector<int64_t>& todo,
                                        const RunnerOptions& options,
                                        const std::function<int64_t()>& next = nullptr,
                                        int64_t already_done = 0, int64_t total = -1);

// The runs of one shard and which of them are still to do: without `resume`
// the parts directory is cleared first; with it, the finished parts are read
// (`finished`, in run order) and only the others are in `todo` (run order).
struct PreparedShard {
  std::vector<int64_t> runs;
  std::vector<RunResult> finished;
  std::vector<int64_t> todo;
};
Result<PreparedShard> PrepareShard(const SweepPlan& plan, const std::string& output_path, bool resume,
                                   int64_t shard_index, int64_t shard_count);

// Puts runs in run order (the order of every table).
void SortByRun(std::vector<RunResult>& runs);

// The single-process sweep of one shard: without `resume` the parts directory
// is cleared first; with it, finished parts are kept and skipped. Returns every
// run of the shard in run order.
Result<std::vector<RunResult>> RunSweep(const SweepPlan& plan, const est::Registry& registry,
                                        const std::string& output_path, bool resume,
                                        int64_t shard_index, int64_t shard_count,
                                        const RunnerOptions& options);

// Removes the parts directory after the final file is committed.
void RemoveParts(const std::string& parts_dir);

}  // namespace peeploc::sweep
