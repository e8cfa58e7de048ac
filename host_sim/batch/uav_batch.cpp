// The batch runner's aircraft path: see uav_batch.hpp.
#include "batch/uav_batch.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>
#include <thread>

namespace batch {

bool is_uav_scenario(const std::string& file) {
  try {
    const toml::table t = toml::parse_file(file);
    const auto p = t["plant"].value<std::string>();
    return p && (*p == "aerosonde" || *p == "aerosonde-linear");
  } catch (const toml::parse_error&) {
    return false;
  }
}

UavRunResult run_uav(const scenario::UavScenario& s, std::size_t run, std::uint64_t seed, double max_duration) {
  design::UavFormationOptions o = design::uav_options(s);
  if (max_duration > 0) o.duration = max_duration;
  UavRunResult r;
  r.scenario = s.name;
  r.run = run;
  r.seed = seed;
  r.r = design::run_uav_lockstep(design::uav_spread(o, seed));
  return r;
}

std::string to_json(const UavRunResult& x) {
  const design::UavFormationResult& r = x.r;
  std::ostringstream s;
  s.precision(9);
  s << "{\"scenario\":\"" << x.scenario << "\",\"run\":" << x.run << ",\"seed\":" << x.seed
    << ",\"converged\":" << (r.converged() ? "true" : "false") << ",\"convergence_time_s\":";
  if (r.converged()) {
    s << *r.convergence_time;
  } else {
    s << "null";
  }
  s << ",\"min_separation_m\":" << r.min_separation << ",\"min_separation_time_s\":" << r.min_separation_time
    << ",\"altitude_band_m\":" << r.alt_dev_max << ",\"altitude_band_after_10s_m\":" << r.alt_dev_after_10s
    << ",\"max_bank_deg\":" << r.max_bank * 57.29577951308232 << ",\"max_body_rate_rad_s\":" << r.max_rate
    << ",\"control_saturated_steps\":" << r.surface_saturated_steps
    << ",\"final_worst_relative_error\":" << r.final_worst_relative_error << '}';
  return s.str();
}

int uav_batch_main(const std::vector<std::string>& files, const UavBatchOptions& o) {
  std::vector<scenario::UavScenario> scen;
  try {
    for (const auto& f : files) scen.push_back(scenario::load_uav_file(f));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "formation-batch: %s\n", e.what());
    return 2;
  }
  const std::uint64_t seed0 = o.seed0.value_or(uav_default_seed);
  const std::size_t jobs = scen.size() * o.runs;
  std::vector<std::string> lines(jobs);
  std::vector<UavRunResult> results(jobs);
  std::atomic<std::size_t> next{0};
  std::atomic<bool> failed{false};
  std::string error;
  auto work = [&]() {
    for (;;) {
      const std::size_t j = next.fetch_add(1);
      if (j >= jobs || failed.load()) return;
      const std::size_t si = j / o.runs, run = j % o.runs;
      try {
        results[j] = run_uav(scen[si], run, seed0 + run, o.max_duration);
        lines[j] = to_json(results[j]);
      } catch (const std::exception& e) {
        if (!failed.exchange(true)) error = e.what();
      }
    }
  };
  unsigned nt = o.threads ? o.threads : std::max(1u, std::thread::hardware_concurrency());
  nt = static_cast<unsigned>(std::min<std::size_t>(nt, std::max<std::size_t>(1, jobs)));
  std::vector<std::thread> pool;
  for (unsigned t = 0; t < nt; ++t) pool.emplace_back(work);
  for (auto& t : pool) t.join();
  if (failed) {
    std::fprintf(stderr, "formation-batch: %s\n", error.c_str());
    return 2;
  }
  std::ofstream file;
  if (!o.out_path.empty()) {
    file.open(o.out_path);
    if (!file) {
      std::fprintf(stderr, "formation-batch: cannot write %s\n", o.out_path.c_str());
      return 2;
    }
  }
  std::ostream& out = o.out_path.empty() ? std::cout : file;
  for (const auto& l : lines) out << l << '\n';
  if (!o.quiet) {
    for (std::size_t si = 0; si < scen.size(); ++si) {
      std::vector<double> tc, sep, alt;
      for (std::size_t r = 0; r < o.runs; ++r) {
        const auto& x = results[si * o.runs + r].r;
        if (x.converged()) tc.push_back(*x.convergence_time);
        sep.push_back(x.min_separation);
        alt.push_back(x.alt_dev_max);
      }
      auto mm = [](std::vector<double> v) {
        if (v.empty()) return std::string("-");
        std::sort(v.begin(), v.end());
        char b[96];
        std::snprintf(b, sizeof b, "%.2f / %.2f / %.2f", v.front(), v[v.size() / 2], v.back());
        return std::string(b);
      };
      std::fprintf(stderr,
                   "%s (aircraft, firmware nodes over in-memory CAN): %zu runs, seeds %llu.., %zu converged; "
                   "min / median / max: convergence %s s, minimum separation %s m, altitude band %s m\n",
                   scen[si].name.c_str(), o.runs, static_cast<unsigned long long>(seed0), tc.size(), mm(tc).c_str(),
                   mm(sep).c_str(), mm(alt).c_str());
    }
  }
  return 0;
}

}  // namespace batch
