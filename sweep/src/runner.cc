// The sweep runner (runner.h).
#include "peeploc/sweep/runner.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <optional>
#include <set>
#include <sstream>

#include "peeploc/eval/run.h"
#include "peeploc/sweep/errors.h"

namespace peeploc::sweep {
namespace {

Error FileError(const std::string& file, std::string message) {
  Error e;
  e.file = file;
  e.message = std::move(message);
  return e;
}

Error SysError(const std::string& file, const std::string& what) {
  return FileError(file, what + ": " + std::strerror(errno));
}

}  // namespace

namespace {

// The statistics of one evaluated run, as a sweep keeps them.
RunResult Reduce(const SweepPlan& plan, int64_t run, const eval::Evaluation& evaluation) {
  RunResult result;
  result.run = run;
  result.point = plan.PointOf(run);
  result.replicate = plan.ReplicateOf(run);
  result.seed = RunSeed(plan.base_seed, result.point, result.replicate);
  const auto& errors = evaluation.errors;
  for (const auto& e : errors.estimators)
    result.rows.push_back({e.name, eval::ComputeBlockStats(e, errors.has_truth)});
  return result;
}

eval::RunTask TaskOf(const SweepPlan& plan, int64_t run) {
  const int64_t point = plan.PointOf(run);
  return {static_cast<size_t>(point), RunSeed(plan.base_seed, point, plan.ReplicateOf(run))};
}

}  // namespace

Result<RunResult> RunOne(const SweepPlan& plan, const est::Registry& registry, int64_t run) {
  const eval::RunTask task = TaskOf(plan, run);
  auto done = eval::RunScenario(registry, plan.scenarios[task.scenario], task.seed,
                                PointSelection(plan, task.scenario));
  if (!done.ok()) return done.error();
  return Reduce(plan, run, done->evaluation);
}

Status CheckEstimators(const SweepPlan& plan, const est::Registry& registry) {
  // Point by point: each has its own `estimators.<label>.<param>` values.
  for (size_t p = 0; p < plan.scenarios.size(); ++p) {
    if (Status s = eval::CheckSelection(registry, std::span(&plan.scenarios[p], 1),
                                        PointSelection(plan, p),
                                        [p](size_t) { return "point " + std::to_string(p); });
        !s.ok())
      return s;
  }
  return Status::Ok();
}

std::vector<int64_t> ShardRuns(const SweepPlan& plan, int64_t index, int64_t count) {
  std::vector<int64_t> runs;
  for (int64_t r = index; r < plan.num_runs(); r += count) runs.push_back(r);
  return runs;
}

std::string PartsDir(const std::string& output_path) { return output_path + ".parts"; }

std::string PartPath(const std::string& parts_dir, int64_t run) {
  char name[40];
  std::snprintf(name, sizeof(name), "run-%09lld.part", static_cast<long long>(run));
  return parts_dir + "/" + name;
}

Result<std::vector<RunResult>> ReadParts(const SweepPlan& plan, const std::string& parts_dir,
                                         const std::vector<int64_t>& runs) {
  std::vector<RunResult> out;
  for (int64_t run : runs) {
    const std::string path = PartPath(parts_dir, run);
    std::ifstream in(path, std::ios::binary);
    if (!in) continue;  // not finished
    std::stringstream ss;
    ss << in.rdbuf();
    auto parsed = ParseRun(ss.str(), path, plan.fingerprint);
    if (!parsed.ok()) return parsed.error();
    if (parsed->run != run)
      return FileError(path, "part file holds run " + std::to_string(parsed->run));
    out.push_back(std::move(parsed).value());
  }
  return out;
}

Status WritePart(const std::string& parts_dir, const RunResult& run, const std::string& fingerprint) {
  const std::string text = SerializeRun(run, fingerprint);
  const std::string path = PartPath(parts_dir, run.run);
  const std::string tmp = path + ".tmp." + std::to_string(getpid());
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) return SysError(tmp, "cannot create part file");
  size_t written = 0;
  while (written < text.size()) {
    const ssize_t n = ::write(fd, text.data() + written, text.size() - written);
    if (n < 0) {
      if (errno == EINTR) continue;
      Error e = SysError(tmp, "cannot write part file");
      ::close(fd);
      ::unlink(tmp.c_str());
      return e;
    }
    written += static_cast<size_t>(n);
  }
  // Durable before visible: data on disk, then the rename, then the directory entry.
  if (::fsync(fd) != 0 || ::close(fd) != 0) {
    Error e = SysError(tmp, "cannot sync part file");
    ::unlink(tmp.c_str());
    return e;
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    Error e = SysError(path, "cannot rename part file into place");
    ::unlink(tmp.c_str());
    return e;
  }
  const int dir = ::open(parts_dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dir >= 0) {
    ::fsync(dir);
    ::close(dir);
  }
  return Status::Ok();
}

Result<std::vector<RunResult>> RunTasks(const SweepPlan& plan, const est::Registry& registry,
                                        const std::string& parts_dir, const std::vector<int64_t>& todo,
                                        const RunnerOptions& options,
                                        const std::function<int64_t()>& next, int64_t already_done,
                                        int64_t total) {
  if (total < 0) total = already_done + static_cast<int64_t>(todo.size());
  std::mutex mutex;  // guards results, progress and `next` (both may call MPI: one at a time)
  std::vector<RunResult> results;
  int64_t done = already_done;
  std::vector<eval::RunTask> tasks;
  for (int64_t run : todo) tasks.push_back(TaskOf(plan, run));
  eval::RunLoopOptions loop;
  loop.threads = options.threads;
  loop.estimators_of = [&plan](size_t point) { return PointSelection(plan, point); };
  if (next) {
    loop.next = [&] {
      std::lock_guard<std::mutex> lock(mutex);
      return next();
    };
  }
  loop.task_label = [&](size_t k) { return "run " + std::to_string(todo[k]); };
  auto status = eval::RunScenarioSeeds(
      registry, plan.scenarios, tasks, loop, [&](size_t k, eval::ScenarioRun& finished) -> Status {
        RunResult r = Reduce(plan, todo[k], finished.evaluation);
        if (options.keep_errors) AttachErrors(r, finished.evaluation.errors);
        if (auto written = WritePart(parts_dir, r, plan.fingerprint); !written.ok()) return written;
        // The returned result is the part's text read back, so a resumed sweep
        // (which reads parts) and an uninterrupted one agree bit for bit.
        auto back = ParseRun(SerializeRun(r, plan.fingerprint), "", plan.fingerprint);
        if (!back.ok()) return back.error();
        std::lock_guard<std::mutex> lock(mutex);
        results.push_back(std::move(back).value());
        ++done;
        if (options.progress) options.progress(done, total);
        return Status::Ok();
      });
  if (!status.ok()) return status.error();
  return results;
}

Result<PreparedShard> PrepareShard(const SweepPlan& plan, const std::string& output_path, bool resume,
                                   int64_t shard_index, int64_t shard_count) {
  const std::string parts_dir = PartsDir(output_path);
  std::error_code ec;
  if (!resume) std::filesystem::remove_all(parts_dir, ec);
  std::filesystem::create_directories(parts_dir, ec);
  if (ec) return FileError(parts_dir, "cannot create the parts directory: " + ec.message());
  PreparedShard shard;
  shard.runs = ShardRuns(plan, shard_index, shard_count);
  if (resume) {
    auto done = ReadParts(plan, parts_dir, shard.runs);
    if (!done.ok()) return done.error();
    shard.finished = std::move(done).value();
  }
  std::set<int64_t> finished;
  for (const auto& r : shard.finished) finished.insert(r.run);
  for (int64_t r : shard.runs)
    if (!finished.count(r)) shard.todo.push_back(r);
  return shard;
}

Result<std::vector<RunResult>> RunSweep(const SweepPlan& plan, const est::Registry& registry,
                                        const std::string& output_path, bool resume,
                                        int64_t shard_index, int64_t shard_count,
                                        const RunnerOptions& options) {
  auto shard = PrepareShard(plan, output_path, resume, shard_index, shard_count);
  if (!shard.ok()) return shard.error();
  std::vector<RunResult> results = std::move(shard->finished);
  auto fresh = RunTasks(plan, registry, PartsDir(output_path), shard->todo, options, nullptr,
                        static_cast<int64_t>(results.size()), static_cast<int64_t>(shard->runs.size()));
  if (!fresh.ok()) return fresh.error();
  for (auto& r : fresh.value()) results.push_back(std::move(r));
  SortByRun(results);
  return results;
}

void SortByRun(std::vector<RunResult>& runs) {
  std::sort(runs.begin(), runs.end(), [](const RunResult& a, const RunResult& b) { return a.run < b.run; });
}

void RemoveParts(const std::string& parts_dir) {
  std::error_code ec;
  std::filesystem::remove_all(parts_dir, ec);
}

}  // namespace peeploc::sweep
