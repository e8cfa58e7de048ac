// Host-side gain design (namespace design): physical (double) parameters of the
// paper's laws -> the fixed-point fc::ControllerConfig / fc::ReferenceConfig the
// firmware runs. All discretisation happens here, in double precision; formulas and
// derivations in docs/control.md. Functions throw std::invalid_argument on parameters
// that cannot be represented or are unstable where that is checked.
#pragma once

#include <array>
#include <complex>
#include <string>
#include <vector>

#include "control/reference.hpp"
#include "control/vehicle_controller.hpp"

namespace design {

// ------------------------------------------------------------------ gains and laws

/// Eq. (8) gains in physical units (1/TU^2, 1/TU).
struct LfGains {
  double kp{0}, kv{0}, cp{0}, cv{0};
};

/// Equal-eigenvalue gains for the paper's four cases (Sec. III): every case gives the
/// per-vehicle characteristic polynomial s^2 + V s + K (Eq. 9).
///   case 1: kp = K, kv = V                    (lead tracking)
///   case 2: cp = K, cv = V                    (reference tracking)
///   case 3: kp = K, kv = w V, cv = (1-w) V    (cp = 0)
///   case 4: kp = w K, cp = (1-w) K, kv = w V, cv = (1-w) V
/// w = lead_weight in (0, 1). Throws for a case outside 1..4 or w outside (0, 1).
LfGains case_gains(int gain_case, double K, double V, double lead_weight = 0.5);

/// K, V with s^2 + V s + K = (s - l1)(s - l2) for real poles l1, l2 < 0.
void gains_from_poles(double l1, double l2, double& K, double& V);

/// The paper's Luenberger gain L = [L1, L2] (Eq. 16): error poles are the roots of
/// s^2 + L1 s + (kp + cp + L2) (Eq. 18).
struct LuenbergerParams {
  double L1{0}, L2{0};
};
/// Roots of s^2 + L1 s + (kp + cp + L2).
std::array<std::complex<double>, 2> luenberger_poles(const LuenbergerParams& p, double kp_plus_cp);
/// The paper's L for error poles at s^2 + a1 s + a0: L1 = a1, L2 = a0 - (kp + cp).
LuenbergerParams luenberger_for_poly(double a1, double a0, double kp_plus_cp);
/// Discrete predictor observer with error poles exp(lambda_j dt) (docs/control.md):
/// l1 = 2 - (z1 + z2), l2 = (z1 z2 - 1 + l1) / dt.
fc::LuenbergerCoef luenberger_coef(const std::array<std::complex<double>, 2>& poles, double dt);

/// Passive filter (Eqs. 20-22): rate tau (1/TU) and the paper's gain k.
struct PassiveParams {
  double tau{0}, k{1};
};
/// alpha = 1 - exp(-tau dt), c1 = (1-q)/(q dt), c2 = dt/2 + q dt/(1-q), q = 1 - alpha,
/// computed from the quantised alpha so the steady state is exact (docs/control.md).
fc::PassiveCoef passive_coef(double tau, double dt);
/// z = (tau / k) phi and back (the firmware keeps z; the paper perturbs phi).
double z_from_phi(double phi, double tau, double k);
double phi_from_z(double z, double tau, double k);
/// Discrete steady-state z for a trajectory with position x, velocity v and constant
/// acceleration a at this sample (the discrete counterpart of Eq. 21 with C = 0):
/// z = x - r, r = B v + A, B = q dt/(1-q), A = -q a dt (dt/2 + B)/(1-q), using the
/// quantised alpha of `coef`.
double passive_steady_z(const fc::PassiveCoef& coef, double x, double v, double a, double dt);
/// The passive filter's state before its first sample, relative to the first position,
/// for a vehicle moving with velocity v and acceleration a at that sample: the discrete
/// steady state one period earlier (x = -v dt + a dt^2 / 2, velocity v - a dt), so that
/// the filter, which folds in the current sample first, gives the steady-state (exact)
/// rate estimate at the first sample. The one computation of the filter's start
/// (vehicle processes, batch, single-process runs, tests; docs/control.md).
double passive_initial_z(const fc::PassiveCoef& coef, double v, double a, double dt);

/// Rate-free law (Eqs. 24-28) and its passive filter for the transform (tau2, k2).
struct RateFreeParams {
  double tau1{0}, k1{0}, gamma{0};
};
/// fb = exp(-tau1 dt), gb = k1 (1 - fb) / tau1, g_eps = gamma + k1^2, g_beta = k1 tau1.
fc::RateFreeCoef rate_free_coef(const RateFreeParams& p, double dt);
/// tau1, k1, gamma with s^3 + tau1 s^2 + (gamma + k1^2) s + gamma tau1 having the real
/// poles p1..p3 < 0; throws if that needs k1^2 <= 0.
RateFreeParams rate_free_from_poles(double p1, double p2, double p3);

/// Command limits and low-speed behaviour of the flatness transform.
struct TransformParams {
  double a_max{1.2};                     ///< DU/TU^2 (paper)
  double omega_max{1.5707963267948966};  ///< rad/TU (paper: 90 deg/TU)
  double v_min{0.05};                    ///< below: keep the direction, divide by v_min
  double heading0{0};                    ///< initial direction (rad)
};

/// Everything of one vehicle's controller in physical units.
struct PhysicalParams {
  double rate_hz{100};
  fc::Law law{fc::Law::LeaderFollower};
  fc::RateSource rate_source{fc::RateSource::Measured};
  LfGains lf{};
  std::array<double, 2> ref_offset{};   ///< D (paper convention: x_r - x in formation)
  LuenbergerParams luenberger{};        ///< the paper's L (poles via Eq. 18)
  PassiveParams passive{};
  RateFreeParams rate_free{};
  TransformParams transform{};
};

/// Physical -> fixed-point configuration (validated; throws std::invalid_argument if
/// fc::ControllerConfig::validate() fails or a value does not fit its format).
fc::ControllerConfig make_controller_config(const PhysicalParams& p);

// ------------------------------------------------------------------ reference

struct ReferenceParams {
  std::array<double, 2> x0{0, 0};   ///< position at t = 0
  std::array<double, 2> v0{0.5, 0}; ///< velocity at t = 0 (paper: 0.5 DU/TU in x)
  std::array<double, 2> a{1, 0};    ///< constant acceleration (paper: 1 DU/TU^2 in x)
};
/// Quantise the reference: V = v0 / R and A = a / R^2 with the largest fraction bits
/// (<= 120) that keep |mantissa| < 2^62. Throws for rate outside [1, 10000] Hz.
fc::ReferenceConfig make_reference(const ReferenceParams& p, unsigned rate_hz);
/// The exact polynomial in double (what the fixed-point reference approximates).
struct RefValue {
  double p, v, a;
};
RefValue reference_value(const ReferenceParams& p, int axis, double t);

// ------------------------------------------------------------------ formation

struct VehicleSpec {
  std::string name;
  int lead{-1};                  ///< index of the lead vehicle, -1: the reference
  std::array<double, 2> slot{};  ///< desired position relative to the reference
};
struct FormationSpec {
  std::vector<VehicleSpec> vehicles;
  ReferenceParams reference{};
};

/// The paper's five-vehicle formation (Fig. 2, Sec. VI.A): V1 leads at the reference;
/// platoon 1: V1 -> V2 -> V3, platoon 2: V1 -> V4 -> V5; slots V2 (-0.1, 0.1),
/// V3 (-0.2, 0.2), V4 (-0.1, -0.1), V5 (-0.2, -0.2) DU; x_r = t^2/2 + t/2, y_r = 0.
FormationSpec paper_formation();
/// D_i = -slot_i (paper convention) and d_i = D_i - D_lead (D_lead = 0 for the reference).
std::array<double, 2> ref_offset(const FormationSpec& f, std::size_t i);
std::array<double, 2> lead_offset(const FormationSpec& f, std::size_t i);
/// |d_i|, the desired distance to the lead (metrics).
double desired_distance(const FormationSpec& f, std::size_t i);
/// Per-vehicle parameters: `base` with this vehicle's offsets and lead source.
std::vector<PhysicalParams> formation_params(const FormationSpec& f, const PhysicalParams& base);

/// This project's default design for the paper's nondimensional runs (docs/control.md,
/// "Default gains"): per-vehicle poles, observer 10x faster, filter rates.
struct PaperDefaults {
  double K{4.0}, V{4.0};             ///< s^2 + 4 s + 4: double pole at -2 / TU
  double observer_factor{10.0};      ///< observer poles = factor * closed-loop poles
  double tau_passive{20.0}, k_passive{50.0};
  RateFreeParams rate_free{4.5, 2.4152294576982398, 0.6666666666666666};  // poles -1, -1.5, -2
};
/// base PhysicalParams for one gain case and estimator with PaperDefaults.
PhysicalParams paper_params(int gain_case, fc::Law law, fc::RateSource rate, double rate_hz = 100,
                            const PaperDefaults& d = {});

}  // namespace design
