// Gain design and conversion to the fixed-point configuration: see design.hpp and
// docs/control.md.
#include "design/design.hpp"

#include <cmath>
#include <stdexcept>

#include "fixed/host_convert.hpp"

namespace design {

namespace {

template <int F>
fx::Q<F> q_checked(double v, const char* what) {
  const double lim = std::ldexp(1.0, 31 - F);
  if (!std::isfinite(v) || v >= lim || v < -lim) {
    throw std::invalid_argument(std::string("design: ") + what + " does not fit its Q format");
  }
  return fx::host::to_q<F>(v);
}

void check_dt(double dt) {
  if (!(dt > 0) || !std::isfinite(dt)) throw std::invalid_argument("design: dt must be > 0");
}

}  // namespace

LfGains case_gains(int gain_case, double K, double V, double w) {
  if (!(w > 0 && w < 1)) throw std::invalid_argument("case_gains: lead_weight must be in (0, 1)");
  switch (gain_case) {
    case 1: return {K, V, 0, 0};
    case 2: return {0, 0, K, V};
    case 3: return {K, w * V, 0, (1 - w) * V};
    case 4: return {w * K, w * V, (1 - w) * K, (1 - w) * V};
    default: throw std::invalid_argument("case_gains: case must be 1..4");
  }
}

void gains_from_poles(double l1, double l2, double& K, double& V) {
  K = l1 * l2;
  V = -(l1 + l2);
}

std::array<std::complex<double>, 2> luenberger_poles(const LuenbergerParams& p, double kpc) {
  const std::complex<double> disc = std::sqrt(std::complex<double>(p.L1 * p.L1 - 4 * (kpc + p.L2), 0));
  return {(-p.L1 + disc) / 2.0, (-p.L1 - disc) / 2.0};
}

LuenbergerParams luenberger_for_poly(double a1, double a0, double kpc) { return {a1, a0 - kpc}; }

fc::LuenbergerCoef luenberger_coef(const std::array<std::complex<double>, 2>& poles, double dt) {
  check_dt(dt);
  const std::complex<double> z1 = std::exp(poles[0] * dt), z2 = std::exp(poles[1] * dt);
  const double sum = (z1 + z2).real(), prod = (z1 * z2).real();
  if (std::abs((z1 + z2).imag()) > 1e-9 || std::abs((z1 * z2).imag()) > 1e-9) {
    throw std::invalid_argument("luenberger_coef: poles must be real or a conjugate pair");
  }
  fc::LuenbergerCoef c;
  const double l1 = 2 - sum;
  c.l1 = q_checked<30>(l1, "l1");
  c.l2 = q_checked<20>((prod - 1 + l1) / dt, "l2");
  c.h = q_checked<30>(dt, "dt");
  c.g = q_checked<30>(dt * dt / 2, "dt^2/2");
  return c;
}

fc::PassiveCoef passive_coef(double tau, double dt) {
  check_dt(dt);
  if (!(tau > 0)) throw std::invalid_argument("passive_coef: tau must be > 0");
  fc::PassiveCoef c;
  c.alpha = q_checked<30>(-std::expm1(-tau * dt), "alpha");
  const double a = fx::host::to_double(c.alpha), q = 1 - a;
  c.c1 = q_checked<20>(a / (q * dt), "c1");
  c.c2 = q_checked<24>(dt / 2 + q * dt / a, "c2");
  return c;
}

double z_from_phi(double phi, double tau, double k) { return tau / k * phi; }
double phi_from_z(double z, double tau, double k) { return k / tau * z; }

double passive_steady_z(const fc::PassiveCoef& coef, double x, double v, double acc, double dt) {
  const double a = fx::host::to_double(coef.alpha), q = 1 - a;
  const double B = q * dt / a;
  const double A = -q * acc * dt * (dt / 2 + B) / a;
  return x - (B * v + A);
}

double passive_initial_z(const fc::PassiveCoef& coef, double v, double a, double dt) {
  return passive_steady_z(coef, -v * dt + a * dt * dt / 2, v - a * dt, a, dt);
}

fc::RateFreeCoef rate_free_coef(const RateFreeParams& p, double dt) {
  check_dt(dt);
  if (!(p.tau1 > 0)) throw std::invalid_argument("rate_free_coef: tau1 must be > 0");
  fc::RateFreeCoef c;
  const double fb = std::exp(-p.tau1 * dt);
  c.fb = q_checked<30>(fb, "fb");
  c.gb = q_checked<24>(p.k1 * (-std::expm1(-p.tau1 * dt)) / p.tau1, "gb");
  c.g_eps = q_checked<16>(p.gamma + p.k1 * p.k1, "gamma + k1^2");
  c.g_beta = q_checked<16>(p.k1 * p.tau1, "k1 tau1");
  return c;
}

RateFreeParams rate_free_from_poles(double p1, double p2, double p3) {
  // (s - p1)(s - p2)(s - p3) = s^3 + c2 s^2 + c1 s + c0
  const double c2 = -(p1 + p2 + p3), c1 = p1 * p2 + p1 * p3 + p2 * p3, c0 = -p1 * p2 * p3;
  RateFreeParams r;
  r.tau1 = c2;
  r.gamma = c0 / c2;
  const double k2 = c1 - r.gamma;
  if (!(k2 > 0) || !(c2 > 0)) throw std::invalid_argument("rate_free_from_poles: poles not reachable (k1^2 <= 0)");
  r.k1 = std::sqrt(k2);
  return r;
}

fc::ControllerConfig make_controller_config(const PhysicalParams& p) {
  if (!(p.rate_hz >= 1 && p.rate_hz <= 10000) || p.rate_hz != std::floor(p.rate_hz)) {
    throw std::invalid_argument("make_controller_config: rate_hz must be an integer in [1, 10000]");
  }
  const double dt = 1.0 / p.rate_hz;
  fc::ControllerConfig c;
  c.rate_hz = static_cast<std::uint32_t>(p.rate_hz);
  c.period = q_checked<30>(dt, "period");
  c.law = p.law;
  c.rate_source = p.rate_source;
  c.lf = fc::LfGains{q_checked<16>(p.lf.kp, "kp"), q_checked<16>(p.lf.kv, "kv"), q_checked<16>(p.lf.cp, "cp"),
                     q_checked<16>(p.lf.cv, "cv")};
  for (std::size_t a = 0; a < 2; ++a) {
    c.ref_offset[a] = q_checked<16>(p.ref_offset[a], "ref_offset");
  }
  if (p.rate_source == fc::RateSource::Luenberger) {
    c.luenberger = luenberger_coef(luenberger_poles(p.luenberger, p.lf.kp + p.lf.cp), dt);
  }
  if (p.rate_source == fc::RateSource::PassiveFilter) c.passive = passive_coef(p.passive.tau, dt);
  if (p.law == fc::Law::RateFree) c.rate_free = rate_free_coef(p.rate_free, dt);
  c.transform.a_max = q_checked<16>(p.transform.a_max, "a_max");
  c.transform.omega_max = q_checked<fx::Rate::frac_bits>(p.transform.omega_max, "omega_max");
  c.transform.v_min = q_checked<16>(p.transform.v_min, "v_min");
  c.transform.c0 = q_checked<30>(std::cos(p.transform.heading0), "cos(heading0)");
  c.transform.s0 = q_checked<30>(std::sin(p.transform.heading0), "sin(heading0)");
  if (c.validate() != fc::ConfigError::Ok) {
    throw std::invalid_argument("make_controller_config: configuration fails validate() (error " +
                                std::to_string(static_cast<int>(c.validate())) + ")");
  }
  return c;
}

namespace {
void quantise_mantissa(double value, std::int64_t& mant, std::int8_t& frac) {
  if (value == 0) {
    mant = 0;
    frac = 32;
    return;
  }
  int e = 0;
  std::frexp(value, &e);  // |value| in [2^(e-1), 2^e)
  int f = 61 - e;         // |value| 2^f < 2^61 < 2^62
  if (f > 120) f = 120;
  if (f < 32) throw std::invalid_argument("make_reference: coefficient too large");
  mant = static_cast<std::int64_t>(std::nearbyint(std::ldexp(value, f)));
  frac = static_cast<std::int8_t>(f);
}
}  // namespace

fc::ReferenceConfig make_reference(const ReferenceParams& p, unsigned rate_hz) {
  if (rate_hz < 1 || rate_hz > 10000) throw std::invalid_argument("make_reference: rate_hz must be in [1, 10000]");
  fc::ReferenceConfig r;
  r.rate_hz = rate_hz;
  const double R = rate_hz;
  for (std::size_t a = 0; a < 2; ++a) {
    r.axis[a].x0 = fx::host::to_pos(p.x0[a]);
    quantise_mantissa(p.v0[a] / R, r.axis[a].v_tick, r.axis[a].v_frac);
    quantise_mantissa(p.a[a] / (R * R), r.axis[a].a_tick, r.axis[a].a_frac);
  }
  if (r.validate() != fc::ReferenceError::Ok) throw std::invalid_argument("make_reference: invalid configuration");
  return r;
}

RefValue reference_value(const ReferenceParams& p, int axis, double t) {
  const auto a = static_cast<std::size_t>(axis);
  return {p.x0[a] + p.v0[a] * t + 0.5 * p.a[a] * t * t, p.v0[a] + p.a[a] * t, p.a[a]};
}

FormationSpec paper_formation() {
  FormationSpec f;
  f.vehicles = {{"V1", -1, {0.0, 0.0}},
                {"V2", 0, {-0.1, 0.1}},
                {"V3", 1, {-0.2, 0.2}},
                {"V4", 0, {-0.1, -0.1}},
                {"V5", 3, {-0.2, -0.2}}};
  f.reference = ReferenceParams{{0, 0}, {0.5, 0}, {1, 0}};
  return f;
}

std::array<double, 2> ref_offset(const FormationSpec& f, std::size_t i) {
  const auto& s = f.vehicles.at(i).slot;
  return {-s[0], -s[1]};
}

std::array<double, 2> lead_offset(const FormationSpec& f, std::size_t i) {
  const auto D = ref_offset(f, i);
  const int l = f.vehicles.at(i).lead;
  if (l < 0) return D;
  const auto Dl = ref_offset(f, static_cast<std::size_t>(l));
  return {D[0] - Dl[0], D[1] - Dl[1]};
}

double desired_distance(const FormationSpec& f, std::size_t i) {
  const auto d = lead_offset(f, i);
  return std::hypot(d[0], d[1]);
}

std::vector<PhysicalParams> formation_params(const FormationSpec& f, const PhysicalParams& base) {
  std::vector<PhysicalParams> out;
  for (std::size_t i = 0; i < f.vehicles.size(); ++i) {
    const int l = f.vehicles[i].lead;
    if (l >= static_cast<int>(f.vehicles.size()) || l == static_cast<int>(i)) {
      throw std::invalid_argument("formation_params: bad lead index");
    }
    PhysicalParams p = base;
    p.ref_offset = ref_offset(f, i);
    out.push_back(p);
  }
  return out;
}

PhysicalParams paper_params(int gain_case, fc::Law law, fc::RateSource rate, double rate_hz, const PaperDefaults& d) {
  PhysicalParams p;
  p.rate_hz = rate_hz;
  p.law = law;
  p.rate_source = rate;
  p.lf = case_gains(gain_case, d.K, d.V);
  // Observer: s^2 + a1 s + a0 with the closed-loop polynomial's roots scaled by factor f:
  // (s^2 + V s + K) -> s^2 + f V s + f^2 K.
  const double f = d.observer_factor;
  p.luenberger = luenberger_for_poly(f * d.V, f * f * d.K, p.lf.kp + p.lf.cp);
  p.passive = PassiveParams{d.tau_passive, d.k_passive};
  p.rate_free = d.rate_free;
  return p;
}

}  // namespace design
