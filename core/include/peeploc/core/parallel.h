// OpenMP helpers: the thread budget of a command's -j/--threads N (the cores
// it may use: parallel runs first, then the runs' inner regions), shared by the
// loops that run many independent runs at once (sweep runner, `peeploc paper`,
// `peeploc check`, `run --seeds`) and by `peeploc run` on one dataset.
#pragma once

#include <algorithm>
#include <cstdint>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace peeploc {

// The parallel regions the calling thread starts from now on (the estimators'
// inner regions: APs fitted in parallel, clients fixed in parallel) use at
// most `threads` threads. Without it they start a team over every core
// whatever -j said (OpenMP's default), so `run -j 2` used every core. Results
// do not depend on it: inner regions split independent work by index.
inline void LimitThreads(int threads) {
#ifdef _OPENMP
  omp_set_num_threads(std::max(1, threads));
#else
  (void)threads;
#endif
}

// How a budget of `threads` splits over `tasks` runs: runs first (at most one
// thread per run), and only when a single run thread is left does it take the
// whole budget for its inner regions. Nested teams are never started (OpenMP's
// default max-active-levels of 1 would run them serially anyway), so the
// process uses at most `threads` threads.
struct ThreadSplit {
  int outer = 1;  // runs in parallel
  int inner = 1;  // threads of each run's inner regions
};
inline ThreadSplit SplitThreads(int threads, int64_t tasks) {
  ThreadSplit split;
  threads = std::max(1, threads);
  split.outer = static_cast<int>(std::max<int64_t>(1, std::min<int64_t>(threads, tasks)));
  split.inner = split.outer == 1 ? threads : 1;
  return split;
}

// Call at the top of each thread of a parallel loop over runs, with
// SplitThreads' `inner`. With one thread the outer team counts as an inactive
// region, so without this a run's inner region would start a team over every
// core, and a "1 thread" run would not be one (which also spoils scaling
// measurements).
inline void SetInnerThreads(int inner_threads) { LimitThreads(inner_threads); }

}  // namespace peeploc
