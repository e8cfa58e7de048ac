// Each filter's / observer's discrete response against its continuous-time form.
#include <cmath>
#include <complex>
#include <cstdint>

#include "control/luenberger.hpp"
#include "control/passive_filter.hpp"
#include "control/rate_free.hpp"
#include "design/design.hpp"
#include "fixed/host_convert.hpp"

// CppUTest last: its leak-detector macros must not see the standard headers.
#include <CppUTest/TestHarness.h>

namespace {
double pos_rel(fx::Pos a, fx::Pos b) { return std::ldexp(static_cast<double>(a.raw - b.raw), -32); }
}  // namespace

TEST_GROUP(Filters){};

// Passive filter, step in position at t = 0 from z = 0: the continuous z' = tau (x - z)
// gives z(t) = 1 - exp(-tau t); the discrete z_k = 1 - (1 - alpha)^k equals it at the
// samples. Deviation: alpha is quantised to 2^-31, so |(1-alpha')^k - (1-alpha)^k| <=
// k 2^-31 (1-alpha)^(k-1) <= k 2^-31, plus the accumulated z rounding 2^-33 / alpha.
TEST(Filters, PassiveStepIsTheSampledExponential) {
  for (double tau : {0.5, 5.0, 20.0, 80.0}) {
    const double dt = 0.01;
    const fc::PassiveCoef c = design::passive_coef(tau, dt);
    fc::PassiveFilter f;
    const fx::Pos base = fx::host::to_pos(1e6);
    f.reset(base);
    const fx::Pos one = base.plus(fx::host::to_pos(1.0));
    for (int k = 1; k <= 1000; ++k) {
      (void)f.step(c, one, fx::Accel{});
      const double want = -std::expm1(-tau * k * dt);
      const double tol = k * std::ldexp(1.0, -31) + std::ldexp(1.0, -33) / fx::host::to_double(c.alpha) + 1e-15;
      DOUBLES_EQUAL(want, pos_rel(f.state(), base), tol);
    }
  }
}

// Passive filter on a ramp x = v t (from the discrete steady state, see below) and on
// x = a t^2 / 2: the continuous Eq. (22) estimate is exact at steady state, and so is
// the discrete one with c1, c2 of docs/control.md. Bound: c1 rounding 2^-21 |r|, c2
// rounding 2^-25 |a|, z rounding c1 2^-33 / alpha, narrowing 2^-17; plus the
// transient from starting z at the *continuous* steady state z = x - v/tau + a/tau^2
// (one-sided difference of order dt), which decays as (1 - alpha)^k: checked after
// 60 / (tau dt) samples, where it is < 1e-20.
TEST(Filters, PassiveRateExactForRampAndParabola) {
  for (double tau : {2.0, 20.0}) {
    for (double a : {0.0, 1.0, -3.0}) {
      const double dt = 0.01, v0 = 0.5;
      const fc::PassiveCoef c = design::passive_coef(tau, dt);
      fc::PassiveFilter f;
      const double x0 = 1e5;
      f.reset(fx::host::to_pos(x0 - v0 / tau + a / (tau * tau)));
      const double c1 = fx::host::to_double(c.c1), al = fx::host::to_double(c.alpha);
      const int settle = static_cast<int>(60 / (tau * dt));
      for (int k = 0; k < settle + 200; ++k) {
        const double t = k * dt;
        const double x = x0 + v0 * t + a * t * t / 2;
        const fx::Vel vh = f.step(c, fx::host::to_pos(x), fx::host::to_q<16>(a));
        if (k < settle) continue;
        const double v = v0 + a * t, r = v / c1;
        const double tol = std::ldexp(1.0, -21) * std::fabs(r) + std::ldexp(1.0, -25) * std::fabs(a) +
                           c1 * std::ldexp(1.0, -33) / al + std::ldexp(1.0, -17) + c1 * std::ldexp(1.0, -32);
        DOUBLES_EQUAL(v, fx::host::to_double(vh), tol);
      }
    }
  }
}

// The discrete steady state of design::passive_steady_z differs from the continuous
// Eq. (21) value (x - v/tau + a/tau^2) by O(dt) and converges to it as dt -> 0.
TEST(Filters, PassiveDiscreteSteadyStateTendsToEq21) {
  const double tau = 20, x = 3, v = 0.7, a = 1;
  const double cont = x - v / tau + a / (tau * tau);
  double prev = 0;
  for (double dt : {0.01, 0.005, 0.0025}) {
    const double d = std::fabs(design::passive_steady_z(design::passive_coef(tau, dt), x, v, a, dt) - cont);
    if (prev > 0) CHECK(d < 0.6 * prev);
    prev = d;
  }
  CHECK(prev < 0.01);
}

// Rate-free beta filter, constant eps: the exact ZOH discretisation reproduces the
// continuous beta(t) = (k1/tau1) eps (1 - exp(-tau1 t)) at the samples. Deviation: fb
// and gb quantised to 2^-31 and 2^-25 (relative to the 2^-24 format), propagated as a
// geometric sum: |dbeta| <= (|beta|max 2^-31 + |eps| 2^-25 + 2^-32) / (1 - fb).
TEST(Filters, RateFreeBetaStepIsExact) {
  for (double tau1 : {0.5, 4.5, 30.0}) {
    const double dt = 0.01, k1 = 2.4, eps = 0.3;
    const fc::RateFreeCoef c = design::rate_free_coef({tau1, k1, 0.7}, dt);
    fc::RateFreeLaw law;
    law.reset(fx::Q<16>{});
    const fx::Pos base = fx::host::to_pos(5e5);
    const fc::RefAxisSample ref{base.plus(fx::host::to_q<16>(eps)), fx::Vel{}, fx::Accel{}};
    const double fb = fx::host::to_double(c.fb);
    const double bmax = k1 / tau1 * eps;
    const double tol = (bmax * std::ldexp(1.0, -31) + eps * std::ldexp(1.0, -25) + std::ldexp(1.0, -32)) / (1 - fb) +
                       std::ldexp(1.0, -17) * k1 / tau1;  // eps itself is a Q16 value
    for (int k = 1; k <= 2000; ++k) {
      (void)law.step(c, fx::Dist{}, ref, base);
      const double want = bmax * -std::expm1(-tau1 * k * dt);
      DOUBLES_EQUAL(want, std::ldexp(static_cast<double>(law.beta().raw), -32), tol);
    }
  }
}

// Luenberger observer as the firmware computes it: its one-step error map, identified
// by running the fixed-point update on unit perturbations (u = 0, y = 0), has the
// eigenvalues exp(lambda dt) of the continuous error poles. Identification: a
// perturbation of 1 unit and <= 3 roundings of 2^-33 per entry give entry errors
// e_m <= 3 * 2^-33; coefficients are quantised by 2^-31 (l1) and 2^-21 (l2). The trace
// and determinant then move by dtr <= 2 e_m + 2^-31 and ddet <= 4 e_m + 2^-31 + dt 2^-21
// (entries <= 1 in magnitude), the simple roots by <= (dtr + ddet) / |z1 - z2|.
TEST(Filters, LuenbergerErrorPolesAreExpLambdaDt) {
  const double dt = 0.01;
  for (auto poles : {std::array<std::complex<double>, 2>{{{-30, 0}, {-45, 0}}},
                     std::array<std::complex<double>, 2>{{{-20, 15}, {-20, -15}}},
                     std::array<std::complex<double>, 2>{{{-5, 0}, {-80, 0}}}}) {
    const fc::LuenbergerCoef c = design::luenberger_coef(poles, dt);
    const double h = 1.0;
    double M[2][2];
    for (int j = 0; j < 2; ++j) {
      fc::LuenbergerObserver o;
      // error e = x - x_hat with y = 0: x_hat = -e_p, v_hat = -e_v
      o.reset(fx::host::to_pos(j == 0 ? -h : 0.0), fx::host::to_q<16>(j == 1 ? -h : 0.0));
      o.update(c, fx::Pos{}, fx::Accel{});
      M[0][j] = -fx::host::to_double(o.position()) / h;
      M[1][j] = -std::ldexp(static_cast<double>(o.rate_hi().raw), -32) / h;
    }
    const double tr = M[0][0] + M[1][1], det = M[0][0] * M[1][1] - M[0][1] * M[1][0];
    const std::complex<double> disc = std::sqrt(std::complex<double>(tr * tr - 4 * det, 0));
    const std::complex<double> r1 = (tr + disc) / 2.0, r2 = (tr - disc) / 2.0;
    const std::complex<double> z1 = std::exp(poles[0] * dt), z2 = std::exp(poles[1] * dt);
    const double em = 3 * std::ldexp(1.0, -33);
    const double tol = (2 * em + std::ldexp(1.0, -31) + 4 * em + std::ldexp(1.0, -31) + dt * std::ldexp(1.0, -21)) /
                       std::abs(z1 - z2);
    const double e = std::min(std::abs(r1 - z1) + std::abs(r2 - z2), std::abs(r1 - z2) + std::abs(r2 - z1));
    std::printf("\n  observer poles %g%+gi: |z_fixed - exp(lambda dt)| = %.3g (tol %.3g)", poles[0].real(),
                poles[0].imag(), e, tol);
    CHECK(e <= tol);
  }
}

// Luenberger with an initial rate error on an exactly known double integrator with
// constant input: the estimate error obeys e+ = M e + r (M = [[1 - l1, dt], [-l2, 1]],
// r the roundings: 3 * 2^-33 in the update plus (l1 + l2) 2^-33 from sampling y), so
// after N steps |e_v| <= ||M^N|| 0.3 + sum_j ||M^j|| (3 + l1 + l2) 2^-33 + 2^-17.
TEST(Filters, LuenbergerConvergesOnKnownInput) {
  const double dt = 0.01, a = 1.0;
  const fc::LuenbergerCoef c = design::luenberger_coef({std::complex<double>(-20, 0), std::complex<double>(-25, 0)}, dt);
  const double l1 = fx::host::to_double(c.l1), l2 = fx::host::to_double(c.l2);
  fc::LuenbergerObserver o;
  o.reset(fx::host::to_pos(0), fx::host::to_q<16>(0.5 + 0.3));  // rate error 0.3
  const int N = 300;
  double P[2][2] = {{1, 0}, {0, 1}}, sum = 0;
  auto norm = [&] { return std::max(std::fabs(P[0][0]) + std::fabs(P[0][1]), std::fabs(P[1][0]) + std::fabs(P[1][1])); };
  for (int k = 0; k < N; ++k) {
    sum += norm();
    const double M[2][2] = {{1 - l1, dt}, {-l2, 1}};
    const double Q[2][2] = {{M[0][0] * P[0][0] + M[0][1] * P[1][0], M[0][0] * P[0][1] + M[0][1] * P[1][1]},
                            {M[1][0] * P[0][0] + M[1][1] * P[1][0], M[1][0] * P[0][1] + M[1][1] * P[1][1]}};
    for (int i = 0; i < 2; ++i)
      for (int j = 0; j < 2; ++j) P[i][j] = Q[i][j];
    const double t = k * dt;
    o.update(c, fx::host::to_pos(0.5 * t + a * t * t / 2), fx::host::to_q<16>(a));
  }
  const double tol = norm() * 0.3 + sum * (3 + l1 + l2) * std::ldexp(1.0, -33) + std::ldexp(1.0, -17);
  std::printf("\n  Luenberger after %d steps: |e_v| bound %.3g", N, tol);
  DOUBLES_EQUAL(0.5 + a * N * dt, fx::host::to_double(o.rate()), tol);
}
