// Study thread pool and progress bar: see study.hpp.
#include "batch/study.hpp"

#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <exception>
#include <mutex>
#include <thread>

namespace batch {

namespace {
double now_s() {
  using clock = std::chrono::steady_clock;
  return std::chrono::duration<double>(clock::now().time_since_epoch()).count();
}
}  // namespace

std::vector<Job> make_jobs(std::size_t scenarios, std::size_t runs, std::uint64_t seed0, const RunOptions& opt) {
  std::vector<Job> jobs;
  jobs.reserve(scenarios * runs);
  for (std::size_t s = 0; s < scenarios; ++s) {
    for (std::size_t r = 0; r < runs; ++r) jobs.push_back(Job{s, r, seed0 + r, opt});
  }
  return jobs;
}

std::vector<Job> make_jobs(std::size_t scenarios, std::size_t runs, std::optional<std::uint64_t> seed0,
                           const RunOptions& opt) {
  if (seed0) return make_jobs(scenarios, runs, *seed0, opt);
  std::vector<Job> jobs = make_jobs(scenarios, runs, std::uint64_t{0}, opt);
  for (Job& j : jobs) j.own_seeds = true;
  return jobs;
}

std::vector<RunResult> run_jobs(const std::vector<scenario::Scenario>& scenarios, const std::vector<Job>& jobs,
                                unsigned threads, const ProgressFn& progress) {
  if (threads == 0) threads = std::max(1u, std::thread::hardware_concurrency());
  if (threads > jobs.size()) threads = static_cast<unsigned>(std::max<std::size_t>(1, jobs.size()));
  std::vector<RunResult> results(jobs.size());
  std::vector<std::exception_ptr> errors(jobs.size());
  std::atomic<std::size_t> next{0}, done{0};
  std::mutex progress_mutex;
  auto worker = [&] {
    while (true) {
      const std::size_t j = next.fetch_add(1);
      if (j >= jobs.size()) return;
      try {
        const Job& job = jobs[j];
        results[j] = job.own_seeds ? run_own_seeds(scenarios.at(job.scenario), job.run, job.options)
                                   : run_one(scenarios.at(job.scenario), job.run, job.seed, job.options);
      } catch (...) {
        errors[j] = std::current_exception();
      }
      const std::size_t d = done.fetch_add(1) + 1;
      if (progress) {
        const std::lock_guard<std::mutex> lock(progress_mutex);
        progress(d, jobs.size());
      }
    }
  };
  std::vector<std::thread> pool;
  for (unsigned t = 1; t < threads; ++t) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  for (const auto& e : errors) {
    if (e) std::rethrow_exception(e);
  }
  return results;
}

ProgressBar::ProgressBar(std::string label) : label_(std::move(label)), start_(now_s()), tty_(isatty(2) != 0) {}

void ProgressBar::update(std::size_t done, std::size_t total) {
  const double t = now_s();
  const double frac = total == 0 ? 1.0 : static_cast<double>(done) / static_cast<double>(total);
  if (tty_) {
    if (done != total && t - last_draw_ < 0.1) return;
    last_draw_ = t;
    constexpr int width = 30;
    const int fill = static_cast<int>(frac * width + 0.5);
    std::string bar(static_cast<std::size_t>(fill), '#');
    bar.append(static_cast<std::size_t>(width - fill), '.');
    std::fprintf(stderr, "\r%s [%s] %zu/%zu runs %.1f s ", label_.c_str(), bar.c_str(), done, total, t - start_);
    std::fflush(stderr);
  } else {
    const int decile = static_cast<int>(frac * 10);
    if (decile == last_decile_) return;
    last_decile_ = decile;
    std::fprintf(stderr, "%s: %zu/%zu runs %.1f s\n", label_.c_str(), done, total, t - start_);
  }
}

void ProgressBar::finish() {
  if (tty_) std::fprintf(stderr, "\n");
}

}  // namespace batch
