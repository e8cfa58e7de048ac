// The fixed-point laws against independent long-double implementations of the same
// discrete equations with the same (quantised) coefficients and inputs. Tolerances
// are derived from the Q formats in each test's comment, never tuned.
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>

#include "control/flatness.hpp"
#include "control/leader_follower.hpp"
#include "control/luenberger.hpp"
#include "control/passive_filter.hpp"
#include "control/rate_free.hpp"
#include "design/design.hpp"
#include "fixed/host_convert.hpp"
#include "seed.hpp"

// CppUTest last: its leak-detector macros must not see the standard headers.
#include <CppUTest/TestHarness.h>

namespace {

using ld = long double;
const ld kQ16 = std::ldexp(1.0L, -16);  // LSB of Q15.16
const ld kHalf16 = std::ldexp(1.0L, -17);
const ld kHalf32 = std::ldexp(1.0L, -33);

template <int F>
ld val(fx::Q<F> q) {
  return std::ldexp(static_cast<ld>(q.raw), -F);
}
/// a - b exactly (the raw difference is an exact int64 for the ranges used here).
ld diff(fx::Pos a, fx::Pos b) { return std::ldexp(static_cast<ld>(a.raw - b.raw), -32); }
ld clamp16(ld v) { return std::clamp(v, -32768.0L, 32768.0L - kQ16); }

fx::Pos pos_near(std::mt19937_64& rng, fx::Pos base, double spread) {
  std::uniform_real_distribution<double> u(-spread, spread);
  return base.plus(fx::Pos::from_raw(static_cast<std::int64_t>(std::ldexp(u(rng), 32))));
}

template <int F>
fx::Q<F> rq(std::mt19937_64& rng, double lo, double hi) {
  return fx::host::to_q<F>(std::uniform_real_distribution<double>(lo, hi)(rng));
}

}  // namespace

TEST_GROUP(Laws){};

// Eq. (8). Oracle: the same sum in long double from exact position differences, with
// each position error and the result clamped to Q15.16 like the fixed code.
// Fixed code: each of the two position errors rounded once (<= 2^-17), products and
// sum exact, one final rounding (<= 2^-17): |du| <= 2^-17 (1 + |kp| + |cp|).
TEST(Laws, LeaderFollowerMatchesOracle) {
  std::mt19937_64 rng(control_test::test_seed("Laws.LeaderFollowerMatchesOracle"));
  std::uniform_real_distribution<double> far(-1.5e7, 1.5e7);
  for (int i = 0; i < 20000; ++i) {
    const fc::LfGains g{rq<16>(rng, 0, 60), rq<16>(rng, 0, 60), rq<16>(rng, 0, 60), rq<16>(rng, 0, 60)};
    const fc::LeaderFollowerLaw law(g);
    // huge absolute positions (up to 1.5e7 units out), small relative errors
    const fx::Pos base = fx::host::to_pos(far(rng));
    const double spread = (i % 10 == 0) ? 40000.0 : 2.0;  // some saturating errors
    fc::RefAxisSample ref{pos_near(rng, base, spread), rq<16>(rng, -200, 200), rq<16>(rng, -5, 5)};
    const fc::AxisState self{pos_near(rng, base, spread), rq<16>(rng, -200, 200)};
    const fc::AxisState lead{pos_near(rng, base, spread), rq<16>(rng, -200, 200)};
    const fx::Dist D = rq<16>(rng, -1, 1), d = rq<16>(rng, -1, 1);
    const fx::Accel u = law.step(ref, D, d, self, lead);

    const ld e_lead = clamp16(diff(lead.p, self.p) - val(d));
    const ld e_ref = clamp16(diff(ref.p, self.p) - val(D));
    const ld ev_lead = clamp16(val(lead.v) - val(self.v)), ev_ref = clamp16(val(ref.v) - val(self.v));
    const ld want = clamp16(val(g.kp) * e_lead + val(g.kv) * ev_lead + val(g.cp) * e_ref + val(g.cv) * ev_ref + val(ref.a));
    const ld tol = kHalf16 * (1 + val(g.kp) + val(g.cp)) + 1e-12L;
    DOUBLES_EQUAL(static_cast<double>(want), static_cast<double>(val(u)), static_cast<double>(tol));
  }
}

TEST(Laws, LeaderFollowerKeepsResolutionFarOut) {
  // 1.12e7 units out (24 h at 130 m/s), errors of a few LSB: exact.
  const fc::LfGains g{fx::Gain::one(), fx::Gain::zero(), fx::Gain::zero(), fx::Gain::zero()};
  const fc::LeaderFollowerLaw law(g);
  const fx::Pos far = fx::host::to_pos(130.0 * 86400.0);
  const fc::RefAxisSample ref{far, fx::Vel{}, fx::Accel{}};
  const fc::AxisState self{far, fx::Vel{}};
  const fc::AxisState lead{far.plus(fx::Dist::from_raw(3)), fx::Vel{}};
  CHECK_EQUAL(3, law.step(ref, fx::Dist{}, fx::Dist{}, self, lead).raw);
  CHECK_EQUAL(3 - 5, law.step(ref, fx::Dist{}, fx::Dist::from_raw(5), self, lead).raw);
}

// Eqs. (24)-(28), exact ZOH beta filter. Oracle: same recurrence in long double with
// exact eps. The fixed eps is rounded (<= 2^-17); beta gets two roundings of 2^-33 per
// step, so |dbeta| <= (gb 2^-17 + 2^-32) / (1 - fb) and
// |du| <= 2^-17 (1 + g_eps) + g_beta |dbeta| + 2^-33.
TEST(Laws, RateFreeMatchesOracle) {
  std::mt19937_64 rng(control_test::test_seed("Laws.RateFreeMatchesOracle"));
  for (int trial = 0; trial < 50; ++trial) {
    const double dt = 1.0 / (10 + static_cast<double>(rng() % 1000));
    const design::RateFreeParams p{std::uniform_real_distribution<double>(0.5, 20)(rng),
                                   std::uniform_real_distribution<double>(0.1, 5)(rng),
                                   std::uniform_real_distribution<double>(0.1, 5)(rng)};
    const fc::RateFreeCoef c = design::rate_free_coef(p, dt);
    fc::RateFreeLaw law;
    law.reset(fx::Q<16>{});
    ld beta = 0;
    const fx::Pos base = fx::host::to_pos(std::uniform_real_distribution<double>(-1e6, 1e6)(rng));
    const fx::Dist D = rq<16>(rng, -1, 1);
    const ld dbeta = (val(c.gb) * kHalf16 + 2 * kHalf32) / (1 - val(c.fb));
    const ld tol = kHalf16 * (1 + val(c.g_eps)) + val(c.g_beta) * dbeta + kHalf32 + 1e-12L;
    for (int k = 0; k < 500; ++k) {
      const fc::RefAxisSample ref{pos_near(rng, base, 3), fx::Vel{}, rq<16>(rng, -2, 2)};
      const fx::Pos x = pos_near(rng, base, 3);
      const fx::Accel u = law.step(c, D, ref, x);
      const ld eps = diff(ref.p, x) - val(D);
      const ld want = val(c.g_eps) * eps - val(c.g_beta) * beta + val(ref.a);
      beta = val(c.fb) * beta + val(c.gb) * eps;
      DOUBLES_EQUAL(static_cast<double>(want), static_cast<double>(val(u)), static_cast<double>(tol));
    }
  }
}

// Predictor observer. Oracle: the same recurrence in long double. The fixed update
// rounds three terms of the position update and two of the rate update to 2^-33
// each, r = (3, 2) 2^-33 per step; the deviation obeys d+ = M d + r with
// M = [[1 - l1, h], [-l2, 1]], so |d_k| <= sum_j ||M^j||_inf * 3 * 2^-33, and the
// output rate adds 2^-17 of narrowing.
TEST(Laws, LuenbergerMatchesOracle) {
  std::mt19937_64 rng(control_test::test_seed("Laws.LuenbergerMatchesOracle"));
  for (int trial = 0; trial < 40; ++trial) {
    const double dt = 1.0 / (20 + static_cast<double>(rng() % 500));
    const double a = std::uniform_real_distribution<double>(5, 60)(rng);
    const double b = std::uniform_real_distribution<double>(5, 60)(rng);
    const fc::LuenbergerCoef c = design::luenberger_coef({std::complex<double>(-a, 0), std::complex<double>(-b, 0)}, dt);
    Eigen::Matrix2d M;
    M << 1 - static_cast<double>(val(c.l1)), static_cast<double>(val(c.h)), -static_cast<double>(val(c.l2)), 1;
    const int N = 400;
    double gain_sum = 0;
    Eigen::Matrix2d P = Eigen::Matrix2d::Identity();
    for (int j = 0; j < N; ++j) {
      gain_sum += P.cwiseAbs().rowwise().sum().maxCoeff();
      P = M * P;
    }
    const ld dmax = static_cast<ld>(gain_sum) * 3 * kHalf32;

    const fx::Pos base = fx::host::to_pos(std::uniform_real_distribution<double>(-1e7, 1e7)(rng));
    fc::LuenbergerObserver obs;
    const fx::Vel v0 = rq<16>(rng, -50, 50);
    obs.reset(base, v0);
    ld p = 0, v = val(v0);  // oracle position relative to base
    for (int k = 0; k < N; ++k) {
      DOUBLES_EQUAL(static_cast<double>(v), static_cast<double>(val(obs.rate())), static_cast<double>(dmax + kHalf16));
      DOUBLES_EQUAL(static_cast<double>(p), static_cast<double>(diff(obs.position(), base)), static_cast<double>(dmax));
      const fx::Pos y = pos_near(rng, base, 5);
      const fx::Accel u = rq<16>(rng, -3, 3);
      const ld innov = diff(y, base) - p;
      const ld pn = p + val(c.h) * v + val(c.g) * val(u) + val(c.l1) * innov;
      v = v + val(c.h) * val(u) + val(c.l2) * innov;
      p = pn;
      obs.update(c, y, u);
    }
  }
}

// Passive filter. Oracle: same recurrence in long double. z gets one 2^-33 rounding per
// step and (1 - alpha) contraction: |dz| <= 2^-33 / alpha; the estimate adds c1 |dz|,
// two 2^-33 roundings and the 2^-17 narrowing.
TEST(Laws, PassiveFilterMatchesOracle) {
  std::mt19937_64 rng(control_test::test_seed("Laws.PassiveFilterMatchesOracle"));
  for (int trial = 0; trial < 40; ++trial) {
    const double dt = 1.0 / (10 + static_cast<double>(rng() % 1000));
    // c1 = (e^(tau dt) - 1)/dt must fit Q11.20 (< 2048 /s): tau <= ln(1 + 2000 dt)/dt
    const double tau_max = std::min(100.0, std::log1p(2000 * dt) / dt);
    const double tau = std::uniform_real_distribution<double>(0.5, tau_max)(rng);
    const fc::PassiveCoef c = design::passive_coef(tau, dt);
    const fx::Pos base = fx::host::to_pos(std::uniform_real_distribution<double>(-1e7, 1e7)(rng));
    fc::PassiveFilter f;
    f.reset(base);
    ld z = 0;
    const ld dz = kHalf32 / val(c.alpha);
    const ld tol = val(c.c1) * dz + 2 * kHalf32 + kHalf16 + 1e-12L;
    for (int k = 0; k < 500; ++k) {
      const fx::Pos x = pos_near(rng, base, 2);
      const fx::Accel a = rq<16>(rng, -3, 3);
      const fx::Vel v = f.step(c, x, a);
      const ld xr = diff(x, base);
      z = z + val(c.alpha) * (xr - z);
      const ld want = clamp16(val(c.c1) * (xr - z) + val(c.c2) * val(a));
      DOUBLES_EQUAL(static_cast<double>(want), static_cast<double>(val(v)), static_cast<double>(tol));
    }
  }
}

// ------------------------------------------------------------------ flatness transform

TEST_GROUP(Transform){};

// The InvSqrt wrapper keeps its documented meaning (fx::rsqrt's bound, 1.7502 * 2^-30).
TEST(Transform, InvSqrtWrapperMeaning) {
  std::mt19937_64 rng(control_test::test_seed("Transform.InvSqrtWrapperMeaning"));
  double worst = 0;
  for (int i = 0; i < 20000; ++i) {
    const std::uint64_t X = (rng() >> (rng() % 64)) | 1u;
    const fc::InvSqrt r = fc::inv_sqrt_q32(X);
    CHECK(r.k >= -2 && r.k <= 31);
    const ld got = std::ldexp(static_cast<ld>(r.y), r.k - 15 - 30);
    const ld want = 1.0L / std::sqrt(std::ldexp(static_cast<ld>(X), -32));
    worst = std::max(worst, static_cast<double>(std::fabs(got / want - 1)));
  }
  CHECK(worst <= 1.7502 * std::ldexp(1.0, -30));
}

namespace {

struct TfOracle {
  ld vdot, omega, c, s;
  bool low;
};
TfOracle transform_oracle(const fc::TransformConfig& cfg, ld u, ld w, ld vx, ld vy, ld c_prev, ld s_prev) {
  const ld v = std::hypot(vx, vy);
  TfOracle o{};
  const ld vmin = val(cfg.v_min);
  ld vv = v;
  if (v >= vmin && v > 0) {
    o.c = vx / v;
    o.s = vy / v;
  } else {
    o.c = c_prev;
    o.s = s_prev;
    vv = vmin;
    o.low = true;
  }
  o.vdot = o.c * u + o.s * w;
  o.omega = (o.c * w - o.s * u) / vv;
  return o;
}

}  // namespace

// Against the formulas in long double. With e_r = 1.7502 * 2^-30 the relative error of
// 1/v = fx::rsqrt (fixed/fixed_math.hpp, tested in tests/unit/fixed), c and s carry
// |dc| <= e_r + 2^-31 (the Q1.30 rounding); then
//   |dv_dot| <= dc (|u| + |w|) + 2^-17
//   |domega| <= (dc (|u| + |w|) + e_r |c w - s u|) / v + 2^-17
// Values within that tolerance of a limit may legitimately clamp differently; those
// samples only check that the output is within the limit.
TEST(Transform, MatchesOracleRandom) {
  std::mt19937_64 rng(control_test::test_seed("Transform.MatchesOracleRandom"));
  const double er = 1.7502 * std::ldexp(1.0, -30);
  for (int i = 0; i < 50000; ++i) {
    fc::TransformConfig cfg;
    cfg.a_max = rq<16>(rng, 0.1, 30);
    cfg.omega_max = rq<16>(rng, 0.1, 30);
    cfg.v_min = rq<16>(rng, 0.001, 1);
    const double h0 = std::uniform_real_distribution<double>(-3.2, 3.2)(rng);
    cfg.c0 = fx::host::to_q<30>(std::cos(h0));
    cfg.s0 = fx::host::to_q<30>(std::sin(h0));
    fc::FlatnessTransform tf(cfg);
    const double scale = std::pow(10.0, std::uniform_real_distribution<double>(-3, 2.5)(rng));
    const fx::Vel vx = rq<16>(rng, -scale, scale), vy = rq<16>(rng, -scale, scale);
    const fx::Accel u = rq<16>(rng, -40, 40), w = rq<16>(rng, -40, 40);
    const fc::TransformResult r = tf.step(u, w, vx, vy);
    const TfOracle o = transform_oracle(cfg, val(u), val(w), val(vx), val(vy), val(cfg.c0), val(cfg.s0));
    const ld vv = o.low ? val(cfg.v_min) : std::hypot(val(vx), val(vy));
    // The threshold compare itself is exact (integers): the low-speed flag must agree.
    CHECK_EQUAL(o.low, (r.flags & fc::kLowSpeed) != 0);
    const ld dc = er + std::ldexp(1.0L, -31);
    const ld uw = std::fabs(val(u)) + std::fabs(val(w));
    const ld tol_vd = dc * uw + kHalf16 + 1e-15L;
    const ld tol_om = (dc * uw + er * std::fabs(o.c * val(w) - o.s * val(u))) / vv + kHalf16 + 1e-15L;
    DOUBLES_EQUAL(static_cast<double>(o.c), static_cast<double>(val(r.c)), static_cast<double>(dc));
    DOUBLES_EQUAL(static_cast<double>(o.s), static_cast<double>(val(r.s)), static_cast<double>(dc));
    const ld amax = val(cfg.a_max), wmax = val(cfg.omega_max);
    if (std::fabs(std::fabs(o.vdot) - amax) > tol_vd) {
      const ld want = std::clamp(o.vdot, -amax, amax);
      DOUBLES_EQUAL(static_cast<double>(want), static_cast<double>(val(r.v_dot)), static_cast<double>(tol_vd));
      CHECK_EQUAL(std::fabs(o.vdot) > amax, (r.flags & fc::kAccelLimited) != 0);
    }
    if (std::fabs(std::fabs(o.omega) - wmax) > tol_om) {
      const ld want = std::clamp(o.omega, -wmax, wmax);
      DOUBLES_EQUAL(static_cast<double>(want), static_cast<double>(val(r.omega)), static_cast<double>(tol_om));
      CHECK_EQUAL(std::fabs(o.omega) > wmax, (r.flags & fc::kOmegaLimited) != 0);
    }
    CHECK(fx::abs(r.v_dot) <= cfg.a_max);
    CHECK(fx::abs(r.omega) <= cfg.omega_max);
  }
}

// Eq. (10) as a matrix: [v_dot, omega] = T(vx, vy) [u, w], T = (1/v)[[vx, vy], [-vy/v, vx/v]].
TEST(Transform, EqualsPaperMatrixEq10) {
  fc::TransformConfig cfg{fx::host::to_q<16>(1000), fx::host::to_q<16>(1000), fx::host::to_q<16>(0.01),
                          fx::Unit::one(), fx::Unit{}};
  fc::FlatnessTransform tf(cfg);
  const double vx = 0.7, vy = -0.4, u = 0.3, w = 1.1;
  const fc::TransformResult r =
      tf.step(fx::host::to_q<16>(u), fx::host::to_q<16>(w), fx::host::to_q<16>(vx), fx::host::to_q<16>(vy));
  const double qvx = fx::host::to_double(fx::host::to_q<16>(vx)), qvy = fx::host::to_double(fx::host::to_q<16>(vy));
  const double qu = fx::host::to_double(fx::host::to_q<16>(u)), qw = fx::host::to_double(fx::host::to_q<16>(w));
  const double v = std::hypot(qvx, qvy);
  Eigen::Matrix2d T;
  T << qvx / v, qvy / v, -qvy / (v * v), qvx / (v * v);
  const Eigen::Vector2d out = T * Eigen::Vector2d(qu, qw);
  DOUBLES_EQUAL(out(0), fx::host::to_double(r.v_dot), 1e-8 + std::ldexp(1.0, -17));
  DOUBLES_EQUAL(out(1), fx::host::to_double(r.omega), 1e-8 / v + std::ldexp(1.0, -17));
  // and the inverse (effective input) recovers (u, w) when no limit is active
  fx::Accel ue, we;
  fc::FlatnessTransform::effective_input(r, ue, we);
  DOUBLES_EQUAL(qu, fx::host::to_double(ue), 4 * std::ldexp(1.0, -16));
  DOUBLES_EQUAL(qw, fx::host::to_double(we), 4 * std::ldexp(1.0, -16));
}

TEST(Transform, LowSpeedKeepsDirectionAndNeverDividesByZero) {
  fc::TransformConfig cfg{fx::host::to_q<16>(1.2), fx::host::to_q<16>(1.5707963), fx::host::to_q<16>(0.05),
                          fx::host::to_q<30>(std::cos(0.3)), fx::host::to_q<30>(std::sin(0.3))};
  fc::FlatnessTransform tf(cfg);
  // At rest: the configured direction, v_min in the division.
  fc::TransformResult r = tf.step(fx::host::to_q<16>(0.01), fx::host::to_q<16>(0.02), fx::Vel{}, fx::Vel{});
  CHECK(r.flags & fc::kLowSpeed);
  CHECK(r.c == cfg.c0);
  CHECK(r.s == cfg.s0);
  CHECK(r.v == cfg.v_min);
  const double c = std::cos(0.3), s = std::sin(0.3);
  DOUBLES_EQUAL((c * 0.02 - s * 0.01) / 0.05, fx::host::to_double(r.omega), 1e-4);
  // A valid sample updates the direction ...
  r = tf.step(fx::Accel{}, fx::Accel{}, fx::host::to_q<16>(0), fx::host::to_q<16>(0.5));
  CHECK_FALSE(r.flags & fc::kLowSpeed);
  DOUBLES_EQUAL(1.0, fx::host::to_double(r.s), 1e-9);
  // ... which is kept while slow, even for a tiny opposite velocity (1 LSB).
  r = tf.step(fx::host::to_q<16>(1.0), fx::Accel{}, fx::Vel::from_raw(-1), fx::Vel{});
  CHECK(r.flags & fc::kLowSpeed);
  DOUBLES_EQUAL(1.0, fx::host::to_double(r.s), 1e-9);
  // omega = -s u / v_min = -20 -> clamped at -omega_max
  CHECK(r.flags & fc::kOmegaLimited);
  CHECK(r.omega == -cfg.omega_max);
  tf.reset();
  r = tf.step(fx::Accel{}, fx::Accel{}, fx::Vel{}, fx::Vel{});
  CHECK(r.c == cfg.c0);
}

TEST(Transform, ExtremeInputsSaturate) {
  fc::TransformConfig cfg{fx::Accel::max(), fx::Rate::max(), fx::Vel::lsb(), fx::Unit::one(), fx::Unit{}};
  fc::FlatnessTransform tf(cfg);
  fc::TransformResult r = tf.step(fx::Accel::max(), fx::Accel::max(), fx::Vel::max(), fx::Vel::max());
  DOUBLES_EQUAL(std::sqrt(0.5), fx::host::to_double(r.c), 1e-8);
  CHECK(r.v_dot == fx::Accel::max());  // sqrt(2) * max saturates
  r = tf.step(fx::Accel::min(), fx::Accel::max(), fx::Vel::lsb(), fx::Vel{});
  CHECK(r.omega == fx::Rate::max());   // huge / 1 LSB saturates, no overflow
  r = tf.step(fx::Accel::max(), fx::Accel::min(), fx::Vel::lsb(), fx::Vel{});
  CHECK(r.omega == -fx::Rate::max());  // clamped at -omega_max
}
