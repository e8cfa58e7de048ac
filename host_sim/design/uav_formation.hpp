// The paper's UAV case (Sec. VI.B) flown in one process: five aircraft, each with the
// firmware's formation controller (fc::VehicleController, case 4, measured rates) and
// the firmware's fixed-point NZSP autopilot (fa::Autopilot), on the nonlinear
// six-degree-of-freedom Aerosonde or its linear perturbation model. The formation law's
// (v_dot, omega) go to the autopilot, which integrates them into speed and heading
// commands and flies the aircraft (docs/uav.md, "Closed loop"). Vehicles exchange
// their published deviations in memory with one period of delay, as over a bus.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "design/autopilot_design.hpp"
#include "design/design.hpp"
#include "scenario/scenario.hpp"

namespace design {

enum class AircraftPlant { Nonlinear, Linear };

struct UavVehicleInit {
  int lead{-1};                      ///< index of the lead, -1: the reference
  std::array<double, 2> slot{};      ///< desired position relative to the reference (m, north/east)
  std::array<double, 2> pos_error{}; ///< initial position error from the slot (m)
  double speed{25};                  ///< initial airspeed (m/s)
  double heading{0};                 ///< initial heading (rad)
  double alt_error{0};               ///< initial altitude error (m)
};

struct UavFormationOptions {
  AircraftPlant plant{AircraftPlant::Nonlinear};
  double duration{200};       ///< s
  double rate_hz{100};        ///< formation and autopilot rate
  double trim_speed{25}, trim_altitude{100};
  std::array<double, 2> wind{0, 0};   ///< steady wind (m/s, north/east; nonlinear plant)
  // formation law (case 4 of Eq. 8 with equal eigenvalues: s^2 + V s + K per vehicle)
  double K{0.0225}, V{0.3}, lead_weight{0.5};
  double a_max{1.0};          ///< m/s^2
  double omega_max{0.15};     ///< rad/s
  double v_min{10};           ///< m/s (flatness transform)
  std::vector<UavVehicleInit> vehicles;  ///< empty: paper_uav_vehicles()
  bool double_autopilot{false};          ///< fly the double-precision oracle instead of the firmware
  double trace_every{0.1};               ///< s between trace rows (0: no trace)
};

/// The paper's five vehicles: V1 leads at the reference, platoons V1 -> V2 -> V3 and
/// V1 -> V4 -> V5, `sep` m in x and y (slots (-sep, sep), (-2 sep, 2 sep), (-sep, -sep),
/// (-2 sep, -2 sep)); this project's "more widespread" initial errors (docs/uav.md).
std::vector<UavVehicleInit> paper_uav_vehicles(double sep = 100, double speed = 25);

/// One trace row per vehicle.
struct UavTraceRow {
  double t;
  int vehicle;
  double north, east, h;
  std::array<double, 10> dx;  ///< design perturbation [u v w p q r phi theta psi h] about trim
  double phi, theta, psi;     ///< Euler angles (rad)
  std::array<double, 4> controls;  ///< de da dr dt (absolute)
  double v_cmd, psi_cmd, v_dot, omega;
};

struct UavFormationResult {
  std::optional<double> convergence_time;  ///< sim::FormationMetrics (10 % of the desired separation)
  double min_separation{0}, min_separation_time{0};
  double alt_dev_max{0};                   ///< max |h - h_trim| over all vehicles and times (m)
  double alt_dev_after_10s{0};             ///< the same after the first 10 s
  std::array<double, 4> max_control_dev{}; ///< max |control - trim| per control
  double max_bank{0};                      ///< max |phi| (rad)
  double max_rate{0};                      ///< max |p|, |q|, |r| (rad/s)
  double final_worst_relative_error{0};
  long accel_limited_steps{0}, omega_limited_steps{0}, surface_saturated_steps{0};
  std::vector<UavTraceRow> trace;
  [[nodiscard]] bool converged() const { return convergence_time.has_value(); }
};

UavFormationResult run_uav_formation(const UavFormationOptions& opt);

/// The options of a UAV scenario file (scenario::load_uav_file).
UavFormationOptions uav_options(const scenario::UavScenario& s);

}  // namespace design
