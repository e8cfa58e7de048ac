// Single-process closed loop of a formation: one fixed-point fc::VehicleController per
// vehicle on the unicycle plant (sim::unicycle_step, RK4), vehicles exchanging their
// published states directly in memory with one control period of delay (as over a
// bus: everyone steps on the previous period's broadcasts). Used by the
// formation-single app and the closed-loop unit test; the multi-process simulator
// replaces the in-memory exchange with CAN frames.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <vector>

#include "design/design.hpp"

namespace design {

/// Initial condition errors of one vehicle relative to its ideal slot at t = 0.
struct InitialError {
  std::array<double, 2> pos{};   ///< position error (DU)
  double speed{0};               ///< speed error (DU/TU); heading stays `heading`
  double heading{0};             ///< initial heading (rad)
  std::array<double, 2> rate_estimate{};  ///< Luenberger: error of the initial rate estimate
  std::array<double, 2> phi{};            ///< passive filter: error of phi(0) (paper's units)
};

/// The project's default initial errors for the five-vehicle formation: 0.02-0.05 DU
/// position, +-0.1 DU/TU speed around 0.5 DU/TU, heading 0, no estimator errors.
std::vector<InitialError> default_initial_errors();

struct SingleRunOptions {
  int gain_case{4};
  fc::Law law{fc::Law::LeaderFollower};
  fc::RateSource rate_source{fc::RateSource::Measured};
  double duration{10};        ///< TU
  unsigned rate_hz{100};
  int substeps{4};            ///< RK4 substeps per control period
  PaperDefaults defaults{};
  std::vector<InitialError> initial{};   ///< empty: default_initial_errors()
};

struct SingleRunResult {
  std::optional<double> convergence_time;  ///< sim::FormationMetrics definition
  double min_separation{0};
  double max_abs_vdot{0}, max_abs_omega{0};        ///< commanded (after limits)
  double max_abs_u{0}, max_abs_w{0};               ///< flat-space command (before limits)
  long accel_limited_steps{0}, omega_limited_steps{0}, low_speed_steps{0};
  double final_worst_relative_error{0};
  double a_max{0}, omega_max{0};                   ///< the limits as quantised in the firmware
  long steps{0};
  [[nodiscard]] bool converged() const { return convergence_time.has_value(); }
};

/// Run the paper's five-vehicle formation (paper_formation()) with the options.
/// Throws std::invalid_argument for an invalid design.
SingleRunResult run_single_process(const SingleRunOptions& opt);

}  // namespace design
