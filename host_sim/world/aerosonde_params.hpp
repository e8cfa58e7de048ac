// The Aerosonde small UAV of Beard & McLain, "Small Unmanned Aircraft: Theory and
// Practice" (2nd ed.), as the public stand-in for the paper's (non-public) UCAV6.
// Values copied from the project's data file host_sim/scenarios/aircraft/aerosonde.toml,
// which cites, per value, the companion code randybeard/mavsim_public:
//   [P]  mavsim_python/parameters/aerosonde_parameters.py, commit 5a55fc6f3ed4 (same
//        text at HEAD a514cf1056fb, 2024-04-16)
//   [MC] mavsim_python/chap5/model_coef.py, commit 94ce6078a139 (2022-02-16): the
//        authors' trim and linear models at Va = 25 m/s (kAerosondePublished below).
// SI units, angles and surface deflections in rad, throttle 0..1. Body axes x forward,
// y right, z down; NED inertial frame. A negative elevator pitches the nose up.
// See docs/uav.md, "Model".
#pragma once

#include <array>
#include <cmath>
#include <numbers>

namespace sim {

struct AircraftParams {
  // [physical]
  double mass{11.0}, Jx{0.8244}, Jy{1.135}, Jz{1.759}, Jxz{0.1204};
  double S_wing{0.55}, b{2.8956}, c{0.18994}, rho{1.2682}, e{0.9}, gravity{9.81};
  // [longitudinal]
  double C_L_0{0.23}, C_m_0{0.0135}, C_L_alpha{5.61}, C_m_alpha{-2.74};
  double C_L_q{7.95}, C_D_q{0.0}, C_m_q{-38.21};
  double C_L_delta_e{0.13}, C_D_delta_e{0.0135}, C_m_delta_e{-0.99};
  double M{50.0}, alpha0{0.47}, C_D_p{0.0};
  // [lateral]
  double C_Y_0{0.0}, C_ell_0{0.0}, C_n_0{0.0};
  double C_Y_beta{-0.98}, C_ell_beta{-0.13}, C_n_beta{0.073};
  double C_Y_p{0.0}, C_ell_p{-0.51}, C_n_p{0.069};
  double C_Y_r{0.0}, C_ell_r{0.25}, C_n_r{-0.095};
  double C_Y_delta_a{0.075}, C_ell_delta_a{0.17}, C_n_delta_a{-0.011};
  double C_Y_delta_r{0.19}, C_ell_delta_r{0.0024}, C_n_delta_r{-0.069};
  // [propulsion] (McLain's addendum: motor + propeller quadratic in the prop speed)
  double D_prop{0.508};
  double KV{60.0 / (2.0 * std::numbers::pi * 145.0)};  // V s/rad (145 RPM/V)
  double KQ{60.0 / (2.0 * std::numbers::pi * 145.0)};  // N m/A (= KV)
  double R_motor{0.042}, i0{1.5}, V_max{3.7 * 12.0};
  double C_Q2{-0.01664}, C_Q1{0.004970}, C_Q0{0.005230};
  double C_T2{-0.1079}, C_T1{-0.06044}, C_T0{0.09357};

  [[nodiscard]] double AR() const { return b * b / S_wing; }
};

/// The Gamma constants of the book (p. 36) from the inertia.
struct InertiaGammas {
  double g[9];  // g[0] = Gamma, g[1..8] = Gamma_1..Gamma_8
};
inline InertiaGammas inertia_gammas(const AircraftParams& p) {
  InertiaGammas r{};
  const double G = p.Jx * p.Jz - p.Jxz * p.Jxz;
  r.g[0] = G;
  r.g[1] = p.Jxz * (p.Jx - p.Jy + p.Jz) / G;
  r.g[2] = (p.Jz * (p.Jz - p.Jy) + p.Jxz * p.Jxz) / G;
  r.g[3] = p.Jz / G;
  r.g[4] = p.Jxz / G;
  r.g[5] = (p.Jz - p.Jx) / p.Jy;
  r.g[6] = p.Jxz / p.Jy;
  r.g[7] = ((p.Jx - p.Jy) * p.Jx + p.Jxz * p.Jxz) / G;
  r.g[8] = p.Jx / G;
  return r;
}

/// The published trim and linear models at Va = 25 m/s, gamma = 0 ([MC]; the data file's
/// [trim] and [linear_model]). Only the tests and docs/uav.md use them: the project
/// computes its own trim and linearisation from AircraftParams.
struct PublishedAerosonde {
  double Va{25.0};
  double alpha{0.050107}, u{24.968623}, w{1.252151}, e0{0.999686}, e2{0.025051};
  double delta_e{-0.125044}, delta_a{0.001837}, delta_r{-0.000303}, delta_t{0.676775};
  // x_lon = [u, w, q, theta, h], inputs [delta_e, delta_t]
  std::array<std::array<double, 5>, 5> A_lon{{
      {-0.206724, 0.499725, -1.222177, -9.797440, -0.0},
      {-0.560950, -4.463854, 24.370933, -0.496241, -0.0},
      {0.200247, -3.992887, -5.294738, 0.0, -0.0},
      {0.0, 0.0, 0.999974, 0.0, -0.0},
      {0.050086, -0.998745, -0.0, 24.999996, 0.0},
  }};
  std::array<std::array<double, 2>, 5> B_lon{{
      {-0.138152, 8.144472}, {-2.586197, 0.0}, {-36.112390, 0.0}, {0.0, 0.0}, {-0.0, -0.0}}};
  // x_lat = [v, p, r, phi, psi], inputs [delta_a, delta_r]
  std::array<std::array<double, 5>, 5> A_lat{{
      {-0.776772, 1.252151, -24.968623, 9.797686, 0.0},
      {-3.866744, -22.628851, 10.905041, 0.0, 0.0},
      {0.783075, -0.115092, -1.227655, 0.0, 0.0},
      {0.0, 1.0, 0.050149, 0.0, 0.0},
      {0.0, -0.0, 1.001256, 0.0, 0.0},
  }};
  std::array<std::array<double, 2>, 5> B_lat{{
      {1.486172, 3.764969}, {130.883678, -1.796374}, {5.011735, -24.881341}, {0.0, 0.0}, {0.0, 0.0}}};
};

}  // namespace sim
