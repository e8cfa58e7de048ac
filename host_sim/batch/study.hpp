// A study: many runs (scenarios x seeds) spread over a std::thread pool. Every run is
// independent and deterministic (run.hpp), results are stored by job index, so the
// output is the same for any thread count and any scheduling.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <optional>
#include <vector>

#include "batch/run.hpp"
#include "scenario/scenario.hpp"

namespace batch {

struct Job {
  std::size_t scenario{0};   ///< index into the scenario list
  std::size_t run{0};        ///< run number within the scenario
  std::uint64_t seed{0};
  RunOptions options{};
  bool own_seeds{false};     ///< the scenario's own seeds offset by `run` (seed unused)
};

/// Jobs for `runs` runs of every scenario, seeds seed0 + r (r = 0..runs-1), in the
/// order scenario-major, run-minor.
std::vector<Job> make_jobs(std::size_t scenarios, std::size_t runs, std::uint64_t seed0, const RunOptions& opt);
/// The same; without seed0, every run uses its scenario's own seeds offset by the run
/// number (run 0 = the scenario as formation-demo flies it).
std::vector<Job> make_jobs(std::size_t scenarios, std::size_t runs, std::optional<std::uint64_t> seed0,
                           const RunOptions& opt);

/// Called from the pool's threads after each finished job (done count, total).
using ProgressFn = std::function<void(std::size_t done, std::size_t total)>;

/// Run every job on `threads` threads (0: std::thread::hardware_concurrency()).
/// Results in job order. An exception in a run is rethrown (the first one, by job
/// index) after all threads have stopped.
std::vector<RunResult> run_jobs(const std::vector<scenario::Scenario>& scenarios, const std::vector<Job>& jobs,
                                unsigned threads, const ProgressFn& progress = {});

/// A progress bar on stderr: "[#####.....]  52/100 runs  3.1 s"; redraws at most every
/// 0.1 s on a terminal, prints one line per 10 % otherwise.
class ProgressBar {
 public:
  explicit ProgressBar(std::string label);
  void update(std::size_t done, std::size_t total);
  void finish();

 private:
  std::string label_;
  double start_;
  double last_draw_{-1};
  int last_decile_{-1};
  bool tty_;
};

}  // namespace batch
