// Closed-loop analysis with Eigen: the paper's characteristic equations (9), (18),
// (23), (29) checked against matrices built from the *laws* (not copied from the
// printed matrices), the printed errors shown, and the discrete-time loops (plant ZOH
// at dt, coefficients as the firmware runs them) compared with exp(lambda dt).
// Deviation: GCC 12 reports -Wnull-dereference inside Eigen's dynamic-size storage
// (a false positive at -O2); this host-only test file silences it.
#pragma GCC diagnostic ignored "-Wnull-dereference"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <complex>
#include <functional>
#include <random>
#include <vector>

#include "design/design.hpp"
#include "fixed/host_convert.hpp"
#include "seed.hpp"

// CppUTest last: its leak-detector macros must not see the standard headers.
#include <CppUTest/TestHarness.h>

namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;
using cd = std::complex<double>;

/// Characteristic polynomial coefficients [1, c_{n-1}, ..., c_0] (Faddeev-LeVerrier).
VectorXd charpoly(const MatrixXd& A) {
  const auto n = A.rows();
  VectorXd c(n + 1);
  c(0) = 1;
  MatrixXd M = MatrixXd::Zero(n, n);
  const MatrixXd I = MatrixXd::Identity(n, n);
  for (Eigen::Index k = 1; k <= n; ++k) {
    M = A * M + c(k - 1) * I;
    c(k) = -(A * M).trace() / static_cast<double>(k);
  }
  return c;
}

std::vector<cd> eig(const MatrixXd& A) {
  Eigen::EigenSolver<MatrixXd> es(A);
  std::vector<cd> v;
  for (Eigen::Index i = 0; i < A.rows(); ++i) v.push_back(es.eigenvalues()(i));
  return v;
}

std::vector<cd> quad_roots(double b, double c) {  // s^2 + b s + c
  const cd d = std::sqrt(cd(b * b - 4 * c, 0));
  return {(-b + d) / 2.0, (-b - d) / 2.0};
}

/// Every expected root has a distinct match within tol (greedy matching).
bool same_roots(std::vector<cd> got, const std::vector<cd>& want, double tol) {
  if (got.size() != want.size()) return false;
  for (const cd& w : want) {
    auto it = std::min_element(got.begin(), got.end(), [&](cd a, cd b) { return std::abs(a - w) < std::abs(b - w); });
    if (std::abs(*it - w) > tol) return false;
    got.erase(it);
  }
  return true;
}

/// Jacobian of a linear vector field by unit perturbations (exact for linear f).
MatrixXd jacobian(const std::function<VectorXd(const VectorXd&)>& f, Eigen::Index n) {
  MatrixXd J(n, n);
  const VectorXd f0 = f(VectorXd::Zero(n));
  for (Eigen::Index j = 0; j < n; ++j) {
    VectorXd e = VectorXd::Zero(n);
    e(j) = 1;
    J.col(j) = f(e) - f0;
  }
  return J;
}

/// Eq. (8) for one vehicle and one axis, in double.
double law8(const design::LfGains& g, double x, double v, double xl, double vl, double xr, double vr, double ar,
            double D, double d) {
  return g.kp * (xl - x - d) + g.kv * (vl - v) + g.cp * (xr - x - D) + g.cv * (vr - v) + ar;
}

// Root tolerance for eigenvalues from EigenSolver of well-conditioned small matrices
// with simple roots: 1e-9 relative to the largest root magnitude.
constexpr double kEigTol = 1e-9;

}  // namespace

TEST_GROUP(ClosedLoop){};

// Eqs. (5)-(7) -> (9): the full 2n error system of a platoon, closed with Eq. (7), has
// the union of the per-vehicle roots of s^2 + (kv + cv) s + (kp + cp) as eigenvalues,
// and a lower block-triangular form. Random per-vehicle gains, chains of 1..6.
TEST(ClosedLoop, ErrorSystemEq9) {
  std::mt19937_64 rng(control_test::test_seed("ClosedLoop.ErrorSystemEq9"));
  std::uniform_real_distribution<double> g(0.2, 8);
  for (int trial = 0; trial < 200; ++trial) {
    const int n = 1 + static_cast<int>(rng() % 6);
    std::vector<design::LfGains> G(static_cast<std::size_t>(n));
    for (auto& x : G) x = {g(rng), g(rng), g(rng), g(rng)};
    // A, B of Eq. (6)
    MatrixXd A = MatrixXd::Zero(2 * n, 2 * n), B = MatrixXd::Zero(2 * n, n + 1);
    for (int i = 0; i < n; ++i) {
      A(2 * i, 2 * i + 1) = 1;
      B(2 * i + 1, i) = 1;       // + u_{i-1} (column 0 is x_r'')
      B(2 * i + 1, i + 1) = -1;  // - u_i
    }
    // Eq. (7): u = (K + C) e + x_r''
    MatrixXd KC = MatrixXd::Zero(n, 2 * n);
    for (int i = 0; i < n; ++i) {
      const auto& gi = G[static_cast<std::size_t>(i)];
      KC(i, 2 * i) += gi.kp;
      KC(i, 2 * i + 1) += gi.kv;
      for (int j = 0; j <= i; ++j) {
        KC(i, 2 * j) += gi.cp;
        KC(i, 2 * j + 1) += gi.cv;
      }
    }
    const MatrixXd Bu = B.rightCols(n);
    const MatrixXd Acl = A + Bu * KC;
    // the reference acceleration cancels: B_r + B_u 1 = 0
    CHECK((B.col(0) + Bu * VectorXd::Ones(n)).norm() == 0.0);
    // lower block-triangular
    for (int i = 0; i < n; ++i) {
      CHECK(Acl.block(2 * i, 2 * (i + 1), 2, 2 * (n - i - 1)).norm() == 0.0);
    }
    std::vector<cd> want;
    double scale = 1;
    for (const auto& gi : G) {
      for (cd r : quad_roots(gi.kv + gi.cv, gi.kp + gi.cp)) {
        want.push_back(r);
        scale = std::max(scale, std::abs(r));
      }
    }
    // Block-triangular with possibly repeated blocks: roots are computed well to 1e-6.
    CHECK(same_roots(eig(Acl), want, 1e-6 * scale));
  }
}

// The five-vehicle tree of Fig. 2 in absolute coordinates with the law itself
// (Eq. 8, V1's lead = the reference): for the four equal-eigenvalue cases all
// eigenvalues are the roots of s^2 + V s + K, five times.
TEST(ClosedLoop, PaperFormationAllCasesSameEigenvalues) {
  const design::FormationSpec f = design::paper_formation();
  const double K = 4.5, V = 4.5;  // distinct roots -1.5, -3
  for (int c = 1; c <= 4; ++c) {
    const design::LfGains g = design::case_gains(c, K, V);
    auto field = [&](const VectorXd& X) {
      VectorXd dX(10);
      for (std::size_t i = 0; i < 5; ++i) {
        const int l = f.vehicles[i].lead;
        const double x = X(2 * static_cast<Eigen::Index>(i)), v = X(2 * static_cast<Eigen::Index>(i) + 1);
        const double xl = l < 0 ? 0.0 : X(2 * l), vl = l < 0 ? 0.0 : X(2 * l + 1);
        dX(2 * static_cast<Eigen::Index>(i)) = v;
        dX(2 * static_cast<Eigen::Index>(i) + 1) = law8(g, x, v, xl, vl, 0, 0, 0, 0, 0);
      }
      return dX;
    };
    const MatrixXd J = jacobian(field, 10);
    // Five equal blocks coupled below the diagonal: a defective eigenvalue of
    // multiplicity 5, which an eigen-solver only resolves to eps^(1/5). Compare the
    // characteristic polynomial with (s^2 + V s + K)^5 instead (coefficients <= 1e6,
    // Faddeev-LeVerrier on integers-valued entries: relative 1e-9).
    VectorXd want = VectorXd::Ones(1);
    for (int i = 0; i < 5; ++i) {
      VectorXd nw = VectorXd::Zero(want.size() + 2);
      for (Eigen::Index j = 0; j < want.size(); ++j) {
        nw(j) += want(j);
        nw(j + 1) += V * want(j);
        nw(j + 2) += K * want(j);
      }
      want = nw;
    }
    const VectorXd got = charpoly(J);
    for (Eigen::Index j = 0; j < want.size(); ++j) DOUBLES_EQUAL(want(j), got(j), 1e-9 * std::max(1.0, want(j)));
  }
}

// Eqs. (16)-(18): the observer loop of Eq. (17), built from the law with the estimated
// rate and the paper's observer (A1 + A2) x_hat (+ L innovation). Eigenvalues are the
// control roots and the roots of s^2 + L1 s + (kp + cp + L2) (Eq. 18) - not those of
// s^2 + L1 s + L2 (what a textbook observer with the applied input would give).
TEST(ClosedLoop, LuenbergerLoopEq18) {
  std::mt19937_64 rng(control_test::test_seed("ClosedLoop.LuenbergerLoopEq18"));
  std::uniform_real_distribution<double> g(0.5, 6), l(5, 60);
  int distinguishable = 0;
  for (int trial = 0; trial < 100; ++trial) {
    const design::LfGains G{g(rng), g(rng), g(rng), g(rng)};
    const double L1 = l(rng), L2 = l(rng);
    const double K = G.kp + G.cp, V = G.kv + G.cv;
    // state [x, v, x_hat, v_hat]; homogeneous (lead and reference at rest at 0)
    auto field = [&](const VectorXd& X) {
      VectorXd dX(4);
      const double x = X(0), v = X(1), xh = X(2), vh = X(3);
      const double u = law8(G, x, vh, 0, 0, 0, 0, 0, 0, 0);       // measured x, estimated rate
      const double u_model = law8(G, xh, vh, 0, 0, 0, 0, 0, 0, 0);  // (A1 + A2) x_hat
      dX << v, u, vh + L1 * (x - xh), u_model + L2 * (x - xh);
      return dX;
    };
    const MatrixXd J = jacobian(field, 4);
    // J must equal the printed block matrix of Eq. (17)
    MatrixXd A1(2, 2), A2(2, 2), LC(2, 2), M(4, 4);
    A1 << 0, 1, -K, 0;
    A2 << 0, 0, 0, -V;
    LC << L1, 0, L2, 0;
    M << A1, A2, LC, A1 + A2 - LC;
    CHECK((J - M).norm() < 1e-12);
    std::vector<cd> want = quad_roots(V, K), obs = quad_roots(L1, K + L2);
    want.insert(want.end(), obs.begin(), obs.end());
    double scale = 1;
    for (cd r : want) scale = std::max(scale, std::abs(r));
    CHECK(same_roots(eig(J), want, 1e-6 * scale));
    std::vector<cd> wrong = quad_roots(V, K), naive = quad_roots(L1, L2);
    // Where the two readings are distinguishable, the loop follows Eq. (18), not the naive one.
    if (!same_roots(naive, obs, 1e-3 * scale)) {
      wrong.insert(wrong.end(), naive.begin(), naive.end());
      CHECK_FALSE(same_roots(eig(J), wrong, 1e-4 * scale));
      ++distinguishable;
    }
  }
  CHECK(distinguishable > 50);
}

// Eqs. (20)-(23): the passive-filter loop from the law with the rate estimate of
// Eq. (22). Its characteristic polynomial is s^3 + tau s^2 + (K + tau V) s + K tau as
// printed (k does not appear), and the input column for x_r'' is 1 - (kv + cv)/tau
// (garbled in the printed matrix).
TEST(ClosedLoop, PassiveFilterLoopEq23) {
  std::mt19937_64 rng(control_test::test_seed("ClosedLoop.PassiveFilterLoopEq23"));
  std::uniform_real_distribution<double> g(0.5, 6), t(1, 60), kk(1, 100);
  for (int trial = 0; trial < 100; ++trial) {
    const design::LfGains G{g(rng), g(rng), g(rng), g(rng)};
    const double tau = t(rng), k = kk(rng), K = G.kp + G.cp, V = G.kv + G.cv;
    auto rate_est = [&](double x, double phi, double ar) { return tau * x - tau * tau / k * phi + ar / tau; };
    // state [x, v, phi], inputs [x_r, v_r, a_r] (lead at rest at 0)
    auto closed = [&](const VectorXd& X, double xr, double vr, double ar) {
      VectorXd dX(3);
      const double u = law8(G, X(0), rate_est(X(0), X(2), ar), 0, 0, xr, vr, ar, 0, 0);
      dX << X(1), u, -tau * X(2) + k * X(0);
      return dX;
    };
    const MatrixXd J = jacobian([&](const VectorXd& X) { return closed(X, 0, 0, 0); }, 3);
    const VectorXd cp = charpoly(J);
    DOUBLES_EQUAL(tau, cp(1), 1e-9 * tau);
    DOUBLES_EQUAL(K + tau * V, cp(2), 1e-9 * (K + tau * V));
    DOUBLES_EQUAL(K * tau, cp(3), 1e-9 * K * tau);
    const VectorXd b_ar = closed(VectorXd::Zero(3), 0, 0, 1);
    DOUBLES_EQUAL(1 - V / tau, b_ar(1), 1e-12);
    DOUBLES_EQUAL(G.cp, closed(VectorXd::Zero(3), 1, 0, 0)(1), 1e-12);
    DOUBLES_EQUAL(G.cv, closed(VectorXd::Zero(3), 0, 1, 0)(1), 1e-12);
  }
}

// Eqs. (24)-(29): the rate-free loop with the passive filter (tau2, k2) for the
// transform. The filter does not feed back, so the characteristic polynomial is
// (s + tau2)(s^3 + tau1 s^2 + (gamma + k1^2) s + gamma tau1); its s coefficient is
// (tau1 + tau2) gamma + tau2 k1^2. The printed (tau1 + tau2) gamma + tau1 k2^2 is wrong
// (docs/paper-errata.md).
TEST(ClosedLoop, RateFreeLoopEq29) {
  std::mt19937_64 rng(control_test::test_seed("ClosedLoop.RateFreeLoopEq29"));
  std::uniform_real_distribution<double> r(0.3, 10);
  for (int trial = 0; trial < 100; ++trial) {
    const double tau1 = r(rng), k1 = r(rng), gamma = r(rng), tau2 = r(rng), k2 = r(rng);
    auto field = [&](const VectorXd& X) {  // [x, v, beta, phi], x_r = 0, D = 0
      const double eps = -X(0);
      VectorXd dX(4);
      dX << X(1), (gamma + k1 * k1) * eps - k1 * tau1 * X(2), -tau1 * X(2) + k1 * eps, -tau2 * X(3) + k2 * X(0);
      return dX;
    };
    const VectorXd c = charpoly(jacobian(field, 4));
    const double s3 = tau1 + tau2, s2 = tau1 * tau2 + gamma + k1 * k1;
    const double s1_correct = (tau1 + tau2) * gamma + tau2 * k1 * k1;
    const double s1_printed = (tau1 + tau2) * gamma + tau1 * k2 * k2;
    const double s0 = tau1 * tau2 * gamma;
    DOUBLES_EQUAL(s3, c(1), 1e-9 * s3);
    DOUBLES_EQUAL(s2, c(2), 1e-9 * s2);
    DOUBLES_EQUAL(s1_correct, c(3), 1e-9 * s1_correct);
    DOUBLES_EQUAL(s0, c(4), 1e-9 * s0);
    // the printed coefficient differs unless tau1 k2^2 happens to equal tau2 k1^2
    if (std::fabs(tau1 * k2 * k2 - tau2 * k1 * k1) > 1e-3 * s1_correct) {
      CHECK(std::fabs(s1_printed - c(3)) > 1e-6 * s1_correct);
    }
    // and the rate-free cubic factor on its own (Eq. 28 + Eq. 25)
    const VectorXd c3 = charpoly(jacobian(field, 4).topLeftCorner(3, 3));
    DOUBLES_EQUAL(gamma + k1 * k1, c3(2), 1e-9 * (gamma + k1 * k1));
    DOUBLES_EQUAL(gamma * tau1, c3(3), 1e-9 * gamma * tau1);
  }
  // The printed polynomial is not even Hurwitz-equivalent: a concrete case where it
  // has the wrong roots (tau1 = 1, tau2 = 4, k1 = 2, k2 = 0.5, gamma = 1).
  const double tau1 = 1, tau2 = 4, k1 = 2, k2 = 0.5, gamma = 1;
  DOUBLES_EQUAL(5 + 16, (tau1 + tau2) * gamma + tau2 * k1 * k1, 0);
  DOUBLES_EQUAL(5 + 0.25, (tau1 + tau2) * gamma + tau1 * k2 * k2, 0);
}

// ------------------------------------------------------------------ discrete loops

namespace {

/// |log(z)/dt - lambda| over matched roots (greedy); the largest such error.
double s_domain_error(const std::vector<cd>& z, const std::vector<cd>& lambda, double dt) {
  std::vector<cd> s;
  for (cd zz : z) s.push_back(std::log(zz) / dt);
  double worst = 0;
  for (cd l : lambda) {
    auto it = std::min_element(s.begin(), s.end(), [&](cd a, cd b) { return std::abs(a - l) < std::abs(b - l); });
    worst = std::max(worst, std::abs(*it - l));
    s.erase(it);
  }
  return worst;
}

MatrixXd lf_discrete(double K, double V, double dt) {  // ZOH plant, u = -K x - V v
  MatrixXd Phi(2, 2), Gam(2, 1), F(1, 2);
  Phi << 1, dt, 0, 1;
  Gam << dt * dt / 2, dt;
  F << -K, -V;
  return Phi + Gam * F;
}

}  // namespace

// Measured rates: the ZOH loop Phi + Gamma F has the characteristic polynomial
// z^2 - (2 - V dt - K dt^2/2) z + (1 - V dt + K dt^2/2). With z = exp(s dt) it expands to
// dt^2 p(s) + dt^3 s (s^2 + V s/2 + K/2) + O(dt^4), p(s) = s^2 + V s + K, so a simple
// root moves by  s - lambda = -dt lambda^3 / (2 p'(lambda)) + O(dt^2).
// Checked: each root within 10 % of that first-order shift (the O(dt^2) part is
// ~|lambda| dt = 3 % here), and the shift halves with dt.
TEST(ClosedLoop, DiscreteLeaderFollowerNearExpLambdaDt) {
  const double K = 4.5, V = 4.5;
  const std::vector<cd> lam = quad_roots(V, K);
  for (double dt : {0.01, 0.005}) {
    std::vector<cd> s;
    for (cd z : eig(lf_discrete(K, V, dt))) s.push_back(std::log(z) / dt);
    for (cd l : lam) {
      const cd pred = -dt * l * l * l / (2.0 * (2.0 * l + V));
      auto it = std::min_element(s.begin(), s.end(), [&](cd a, cd b) { return std::abs(a - l) < std::abs(b - l); });
      std::printf("  LF ZOH dt=%g lambda=%g: s - lambda = %.4g (first order %.4g)\n", dt, l.real(), (*it - l).real(),
                  pred.real());
      CHECK(std::abs(*it - l - pred) <= 0.1 * std::abs(pred));
    }
  }
  const std::vector<cd> lam0 = quad_roots(V, K);
  const double e1 = s_domain_error(eig(lf_discrete(K, V, 0.01)), lam0, 0.01);
  const double e2 = s_domain_error(eig(lf_discrete(K, V, 0.005)), lam0, 0.005);
  CHECK(e1 / e2 > 1.8 && e1 / e2 < 2.2);
}

// Luenberger in the discrete loop as the firmware runs it (quantised coefficients):
// plant ZOH, u from measured x and the predicted rate, predictor update with the
// applied u. Separation holds, so the loop's roots are the LF ZOH roots and the
// observer roots, which equal exp(lambda dt) up to coefficient quantisation:
// |dl1| <= 2^-31, |dl2| <= 2^-21 move the root sum/product by <= 2^-31 + dt 2^-21 = d,
// hence the roots by <= d / |z1 - z2| (simple roots).
TEST(ClosedLoop, DiscreteLuenbergerPolesExact) {
  const double dt = 0.01, K = 4.5, V = 4.5;
  const std::array<cd, 2> obs{cd(-30, 0), cd(-45, 0)};
  const fc::LuenbergerCoef c = design::luenberger_coef(obs, dt);
  const double l1 = fx::host::to_double(c.l1), l2 = fx::host::to_double(c.l2);
  const double h = fx::host::to_double(c.h), g = fx::host::to_double(c.g);
  MatrixXd M = MatrixXd::Zero(4, 4);  // [x, v, x_hat, v_hat]
  // u = -K x - V v_hat
  M.row(0) << 1, dt, 0, -V * dt * dt / 2;
  M(0, 0) -= K * dt * dt / 2;
  M.row(1) << -K * dt, 1, 0, -V * dt;
  // x_hat+ = x_hat + h v_hat + g u + l1 (x - x_hat); v_hat+ = v_hat + h u + l2 (x - x_hat)
  M.row(2) << l1 - g * K, 0, 1 - l1, h - g * V;
  M.row(3) << l2 - h * K, 0, -l2, 1 - h * V;
  const std::vector<cd> z = eig(M);
  const cd z1 = std::exp(obs[0] * dt), z2 = std::exp(obs[1] * dt);
  const double d = std::ldexp(1.0, -31) + dt * std::ldexp(1.0, -21);
  std::vector<cd> want = eig(lf_discrete(K, V, dt));
  want.push_back(z1);
  want.push_back(z2);
  CHECK(same_roots(z, want, 2 * d / std::abs(z1 - z2) + 1e-12));
}

// The paper's design (10x faster observer, double pole) through design::paper_params:
// the continuous error poles from Eq. (18) map to exp(lambda dt); with a double pole
// the quantisation d splits it by <= sqrt(d).
TEST(ClosedLoop, DiscreteLuenbergerPaperDesign) {
  const design::PhysicalParams p = design::paper_params(4, fc::Law::LeaderFollower, fc::RateSource::Luenberger);
  const fc::ControllerConfig cfg = design::make_controller_config(p);
  const auto lam = design::luenberger_poles(p.luenberger, p.lf.kp + p.lf.cp);
  const double dt = 0.01;
  const double l1 = fx::host::to_double(cfg.luenberger.l1), l2 = fx::host::to_double(cfg.luenberger.l2);
  MatrixXd E(2, 2);
  E << 1 - l1, dt, -l2, 1;
  const double d = std::ldexp(1.0, -31) + dt * std::ldexp(1.0, -21);
  CHECK(same_roots(eig(E), {std::exp(lam[0] * dt), std::exp(lam[1] * dt)}, 2 * std::sqrt(d)));
  DOUBLES_EQUAL(-20.0, lam[0].real(), 1e-6);
}

// Passive filter and rate-free law in the discrete loop (firmware recurrences and
// quantised coefficients, design:: functions) against the continuous roots of Eq. (23)
// and of the rate-free cubic. For simple, well-separated roots the discrete roots
// converge at first order in dt: halving dt halves |s - lambda| (ratio in [1.8, 2.2]).
// The project's default rate-free poles (-1, -1.5, -2) are close together, so there
// the shift is larger (square-root sensitivity: -1.5, -2 become -1.81 +- 0.53i at
// 100 Hz); the loop is still stable (|z| < 1), which is checked too.
namespace {

MatrixXd passive_discrete(double K, double V, double tau, double dt) {
  const fc::PassiveCoef c = design::passive_coef(tau, dt);
  const double a = fx::host::to_double(c.alpha), c1 = fx::host::to_double(c.c1);
  // state [x_k, v_k, z_{k-1}]: z_k = (1-a) z_{k-1} + a x_k, v_hat = c1 (1-a)(x_k - z_{k-1}),
  // u = -K x - V v_hat
  MatrixXd F(1, 3);
  F << -K - V * c1 * (1 - a), 0, V * c1 * (1 - a);
  MatrixXd M = MatrixXd::Zero(3, 3);
  M.row(0) << 1, dt, 0;
  M.row(1) << 0, 1, 0;
  M.row(0) += dt * dt / 2 * F.row(0);
  M.row(1) += dt * F.row(0);
  M.row(2) << a, 0, 1 - a;
  return M;
}

MatrixXd rate_free_discrete(const design::RateFreeParams& p, double dt) {
  const fc::RateFreeCoef c = design::rate_free_coef(p, dt);
  const double fb = fx::host::to_double(c.fb), gb = fx::host::to_double(c.gb);
  const double ge = fx::host::to_double(c.g_eps), gbeta = fx::host::to_double(c.g_beta);
  MatrixXd F(1, 3);  // u = -g_eps x - g_beta beta   (eps = -x)
  F << -ge, 0, -gbeta;
  MatrixXd M = MatrixXd::Zero(3, 3);
  M.row(0) << 1, dt, 0;
  M.row(1) << 0, 1, 0;
  M.row(0) += dt * dt / 2 * F.row(0);
  M.row(1) += dt * F.row(0);
  M.row(2) << -gb, 0, fb;
  return M;
}

double spectral_radius(const MatrixXd& M) {
  double r = 0;
  for (cd z : eig(M)) r = std::max(r, std::abs(z));
  return r;
}

}  // namespace

TEST(ClosedLoop, DiscretePassiveNearExpLambdaDt) {
  const double K = 4, V = 4, tau = 20;  // the project's defaults (docs/control.md)
  const MatrixXd Cc = (MatrixXd(3, 3) << 0, 1, 0, 0, 0, 1, -K * tau, -(K + tau * V), -tau).finished();
  const std::vector<cd> lam = eig(Cc);
  const double e1 = s_domain_error(eig(passive_discrete(K, V, tau, 0.01)), lam, 0.01);
  const double e2 = s_domain_error(eig(passive_discrete(K, V, tau, 0.005)), lam, 0.005);
  const double e3 = s_domain_error(eig(passive_discrete(K, V, tau, 0.0025)), lam, 0.0025);
  std::printf("  passive loop |s - lambda|: dt=0.01 %.3g, 0.005 %.3g, 0.0025 %.3g\n", e1, e2, e3);
  CHECK(e2 / e3 > 1.8 && e2 / e3 < 2.2);
  CHECK(e1 / e2 > 1.7 && e1 / e2 < 2.3);  // |lambda| dt = 0.15 at dt = 0.01: O(dt^2) visible
  CHECK(spectral_radius(passive_discrete(K, V, tau, 0.01)) < 1);
}

TEST(ClosedLoop, DiscreteRateFreeNearExpLambdaDt) {
  const design::RateFreeParams sep = design::rate_free_from_poles(-1, -3, -6);
  const std::vector<cd> lam{cd(-1, 0), cd(-3, 0), cd(-6, 0)};
  // the internal gains are large here (k1 tau1 = 50): the asymptotic regime starts lower
  const double e1 = s_domain_error(eig(rate_free_discrete(sep, 0.0025)), lam, 0.0025);
  const double e2 = s_domain_error(eig(rate_free_discrete(sep, 0.00125)), lam, 0.00125);
  std::printf("  rate-free loop (-1,-3,-6) |s - lambda|: dt=0.0025 %.3g, 0.00125 %.3g\n", e1, e2);
  CHECK(e1 / e2 > 1.8 && e1 / e2 < 2.2);
  const design::RateFreeParams def = design::PaperDefaults{}.rate_free;
  const MatrixXd M = rate_free_discrete(def, 0.01);
  std::printf("  default rate-free loop at 100 Hz: spectral radius %.6f\n", spectral_radius(M));
  CHECK(spectral_radius(M) < 1);
}

// Eq. (12): the Jacobian of T(xd, yd) = [[xd/v, yd/v], [-yd/v^2, xd/v^2]]. The correct
// partial derivatives (checked here by central differences, step 1e-6, truncation
// error O(h^2 |T'''|) < 1e-9 for v ~ 1) are
//   dT/dxd = [[1/v - xd^2/v^3, -xd yd/v^3], [2 xd yd/v^4, 1/v^2 - 2 xd^2/v^4]]
//   dT/dyd = [[-xd yd/v^3, 1/v - yd^2/v^3], [-1/v^2 + 2 yd^2/v^4, -2 xd yd/v^4]]
// The printed (2,1) entry of dT/dxd, -yd xd / v^2, and the printed (1,2) entry of
// dT/dyd, -1/v - yd^2/v^3, are wrong (docs/paper-errata.md).
TEST(ClosedLoop, TransformJacobianEq12) {
  auto T = [](double xd, double yd) {
    const double v = std::hypot(xd, yd);
    Eigen::Matrix2d m;
    m << xd / v, yd / v, -yd / (v * v), xd / (v * v);
    return m;
  };
  const double h = 1e-6;
  for (auto [xd, yd] : {std::pair{0.7, -0.4}, std::pair{1.3, 0.9}, std::pair{-0.5, 1.1}}) {
    const double v = std::hypot(xd, yd), v3 = v * v * v, v4 = v3 * v;
    Eigen::Matrix2d dx, dy;
    dx << 1 / v - xd * xd / v3, -xd * yd / v3, 2 * xd * yd / v4, 1 / (v * v) - 2 * xd * xd / v4;
    dy << -xd * yd / v3, 1 / v - yd * yd / v3, -1 / (v * v) + 2 * yd * yd / v4, -2 * xd * yd / v4;
    const Eigen::Matrix2d fdx = (T(xd + h, yd) - T(xd - h, yd)) / (2 * h);
    const Eigen::Matrix2d fdy = (T(xd, yd + h) - T(xd, yd - h)) / (2 * h);
    CHECK((fdx - dx).cwiseAbs().maxCoeff() < 1e-8);
    CHECK((fdy - dy).cwiseAbs().maxCoeff() < 1e-8);
    // printed entries that differ
    CHECK(std::fabs(-yd * xd / (v * v) - fdx(1, 0)) > 1e-3);
    CHECK(std::fabs(-1 / v - yd * yd / v3 - fdy(0, 1)) > 1e-3);
  }
}
