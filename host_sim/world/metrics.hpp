// Formation metrics by the paper's definitions (Sec. VI.A), computed online so that
// long runs need no stored trace:
//  - convergence time: the time after which every trailing vehicle (each vehicle with
//    a lead vehicle) stays within `tolerance` (10 %) of its desired separation from
//    its lead, | |p_i - p_lead| - |d_i| | <= tolerance * |d_i|, until the end of the run;
//  - minimum separation: the smallest distance between any two vehicles at any sample.
#pragma once

#include <cstddef>
#include <limits>
#include <optional>
#include <vector>

namespace sim {

struct Vec2 {
  double x{0}, y{0};
};

class FormationMetrics {
 public:
  /// lead[i]: index of vehicle i's lead, or -1 for the formation lead (which tracks
  /// the reference and is not a trailing vehicle). desired[i]: |d_i|, the desired
  /// distance from vehicle i to its lead (ignored where lead[i] < 0).
  FormationMetrics(std::vector<int> lead, std::vector<double> desired, double tolerance = 0.10);

  /// Change what vehicle i is judged against from the next sample on: `lead` (an index,
  /// or -1: i is no longer a trailing vehicle) at distance `desired`. Used when a vehicle
  /// is lost and its followers re-form behind its own lead (sim::Reformation).
  void set_lead(std::size_t i, int lead, double desired);

  /// Feed one sample of all vehicle positions (same order as `lead`).
  void observe(double t, const std::vector<Vec2>& positions);

  /// Time of the last entry into the tolerance band, if the formation is inside it at
  /// the latest sample; nullopt if it is outside (not converged yet).
  [[nodiscard]] std::optional<double> convergence_time() const { return inside_since_; }
  [[nodiscard]] double min_separation() const { return min_sep_; }
  [[nodiscard]] double min_separation_time() const { return min_sep_t_; }
  /// Latest spacing error of each vehicle: |p_i - p_lead| - |d_i| (0 for the lead).
  [[nodiscard]] const std::vector<double>& spacing_error() const { return spacing_err_; }
  /// Largest |spacing error| relative to |d_i| at the latest sample.
  [[nodiscard]] double worst_relative_error() const { return worst_rel_; }
  [[nodiscard]] std::size_t samples() const { return samples_; }

 private:
  std::vector<int> lead_;
  std::vector<double> desired_;
  double tol_;
  std::optional<double> inside_since_;
  double min_sep_{std::numeric_limits<double>::infinity()};
  double min_sep_t_{0};
  std::vector<double> spacing_err_;
  double worst_rel_{0};
  std::size_t samples_{0};
};

}  // namespace sim
