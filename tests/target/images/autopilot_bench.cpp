// The autopilot step benchmark: see autopilot_bench.hpp. The float law is the fixed
// one's algorithm (firmware/autopilot/autopilot.hpp) in single precision, written as
// one would with an FPU: the same configuration converted to float outside the
// measured region, commands and integrators as floats, the heading wrapped by +-2 pi.
// Benchmark code only, never part of firmware/.
#include "autopilot_bench.hpp"

#include <array>
#include <cstdint>

#include "autopilot/autopilot.hpp"
#include "golden/generated.hpp"
#include "golden/golden.hpp"
#include "golden/ops_autopilot.hpp"
#include "bench_stats.hpp"
#include "target.hpp"

namespace apbench {

namespace {

constexpr float kPi = 3.14159265f;

float qf(std::int32_t raw, int frac) noexcept {
  float s = 1.0f;
  for (int i = 0; i < frac; ++i) s *= 0.5f;
  return static_cast<float>(raw) * s;
}

struct FloatConfig {
  float T, u_trim, w_trim, speed_trim, theta_trim, h_ref;
  float surf_trim[3], thr_trim;
  float kx[4][10], kxi[4][4], nv[4], nh[4];
  float surf_max, thr_min, thr_max, v_min, v_max;
  float xi_max[4];
};

struct FloatState {
  float v_cmd, psi_cmd, h_cmd;
  float xi[4];
};

struct FloatIn {
  float u, v, w, p, q, r, phi, theta, psi, h, speed, course, v_dot, omega;
};

struct FloatOut {
  float surf[3], thr, v_cmd, psi_cmd;
};

FloatConfig make_config(const fa::AutopilotConfig& c) noexcept {
  FloatConfig f{};
  f.T = qf(c.period.raw, 30);
  f.u_trim = qf(c.u_trim.raw, 16);
  f.w_trim = qf(c.w_trim.raw, 16);
  f.speed_trim = qf(c.speed_trim.raw, 16);
  f.theta_trim = qf(c.theta_trim.raw, 29);
  f.h_ref = qf(c.h_ref.raw, 16);
  for (std::size_t i = 0; i < 3; ++i) f.surf_trim[i] = qf(c.surface_trim[i].raw, 29);
  f.thr_trim = qf(c.throttle_trim.raw, 30);
  for (std::size_t i = 0; i < 4; ++i) {
    for (std::size_t j = 0; j < 10; ++j) f.kx[i][j] = qf(c.kx[i][j].raw, 24);
    for (std::size_t j = 0; j < 4; ++j) f.kxi[i][j] = qf(c.kxi[i][j].raw, 24);
    f.nv[i] = qf(c.n[i][fa::oV].raw, 24);
    f.nh[i] = qf(c.n[i][fa::oH].raw, 24);
    f.xi_max[i] = qf(c.xi_max[i].raw, 20);
  }
  f.surf_max = qf(c.surface_max.raw, 29);
  f.thr_min = qf(c.throttle_min.raw, 30);
  f.thr_max = qf(c.throttle_max.raw, 30);
  f.v_min = qf(c.v_cmd_min.raw, 16);
  f.v_max = qf(c.v_cmd_max.raw, 16);
  return f;
}

float clampf(float v, float lo, float hi) noexcept { return v < lo ? lo : (v > hi ? hi : v); }
float wrapf(float a) noexcept {
  if (a > kPi) a -= 2.0f * kPi;
  if (a <= -kPi) a += 2.0f * kPi;
  return a;
}

[[gnu::noinline]] FloatOut float_step(const FloatConfig& c, FloatState& s, const FloatIn& in) noexcept {
  s.v_cmd = clampf(s.v_cmd + in.v_dot * c.T, c.v_min, c.v_max);
  s.psi_cmd = wrapf(s.psi_cmd + in.omega * c.T);
  const float x[10] = {in.u - c.u_trim,          in.v, in.w - c.w_trim, in.p, in.q, in.r, in.phi,
                       in.theta - c.theta_trim, wrapf(in.psi - s.psi_cmd), in.h - c.h_ref};
  const float ys_v = s.v_cmd - c.speed_trim, ys_h = s.h_cmd - c.h_ref;
  FloatOut o{};
  for (int i = 0; i < 4; ++i) {
    float du = c.nv[i] * ys_v + c.nh[i] * ys_h;
    for (int j = 0; j < 10; ++j) du -= c.kx[i][j] * x[j];
    for (int j = 0; j < 4; ++j) du -= c.kxi[i][j] * s.xi[j];
    if (i < 3) {
      o.surf[i] = clampf(c.surf_trim[i] + du, -c.surf_max, c.surf_max);
    } else {
      o.thr = clampf(c.thr_trim + du, c.thr_min, c.thr_max);
    }
  }
  const float err[4] = {in.speed - s.v_cmd, wrapf(in.course - s.psi_cmd), in.v, in.h - s.h_cmd};
  for (int j = 0; j < 4; ++j) s.xi[j] = clampf(s.xi[j] + c.T * err[j], -c.xi_max[j], c.xi_max[j]);
  o.v_cmd = s.v_cmd;
  o.psi_cmd = s.psi_cmd;
  return o;
}

[[gnu::noinline]] fa::AutopilotOutput fixed_step(fa::Autopilot& a, const fa::AutopilotInput& in) noexcept {
  return a.step(in);
}

using bench::Stats;  // bench_stats.hpp

float absf(float v) noexcept { return v < 0.0f ? -v : v; }

fa::Autopilot g_ap;
FloatConfig g_fc;
FloatState g_fs;

}  // namespace

void run() noexcept {
  const golden::Set* set = nullptr;
  for (std::size_t i = 0; i < golden::generated::kAutopilotSetCount; ++i) {
    if (golden::same_name(golden::generated::kAutopilotSets[i].name, "Autopilot aircraft loop")) {
      set = &golden::generated::kAutopilotSets[i];
    }
  }
  TARGET_CHECK(set != nullptr);
  if (set == nullptr) return;
  const fa::AutopilotConfig& cfg = golden::autopilot::kConfig;
  TARGET_CHECK(g_ap.configure(cfg) == fa::ApConfigError::Ok);
  g_fc = make_config(cfg);
  g_fs = FloatState{g_fc.speed_trim, 0.0f, g_fc.h_ref, {0.0f, 0.0f, 0.0f, 0.0f}};
  Stats fixed, flt;
  float worst = 0.0f;
  std::uint32_t mismatches = 0;
  for (std::uint32_t k = 0; k < set->count; ++k) {
    const golden::Word* v = set->data + k * (std::size_t{set->n_in} + set->n_out);
    const fa::AutopilotInput in = golden::Codec<fa::AutopilotInput>::get(v);
    const fa::AutopilotOutput want = golden::Codec<fa::AutopilotOutput>::get(v + set->n_in);
    const FloatIn fi{qf(in.u.raw, 16),     qf(in.v.raw, 16),     qf(in.w.raw, 16),     qf(in.p.raw, 24),
                     qf(in.q.raw, 24),     qf(in.r.raw, 24),     qf(in.phi.raw, 29),   qf(in.theta.raw, 29),
                     qf(in.psi.raw, 29),   qf(in.h.raw, 16),     qf(in.speed.raw, 16), qf(in.course.raw, 29),
                     qf(in.v_dot.raw, 16), qf(in.omega.raw, 24)};
    std::uint32_t t = target::instr_begin();
    const fa::AutopilotOutput o = fixed_step(g_ap, in);
    fixed.add(target::instr_end(t));
    t = target::instr_begin();
    const FloatOut fo = float_step(g_fc, g_fs, fi);
    flt.add(target::instr_end(t));
    if (!(o == want)) ++mismatches;
    // the same law: surfaces within 1e-3 rad, throttle within 1e-3 (float rounding of
    // h - h_ref at 100 m, 8e-6 m, times the gains; the fixed law's own quantisation)
    for (std::size_t i = 0; i < 3; ++i) {
      const float e = absf(fo.surf[i] - qf(o.surface[i].raw, 29));
      if (e > worst) worst = e;
    }
    const float e = absf(fo.thr - qf(o.throttle.raw, 30));
    if (e > worst) worst = e;
  }
  TARGET_CHECK(mismatches == 0);
  TARGET_CHECK(worst < 1e-3f);
  target::write("autopilot step fixed: ");
  target::write_u(fixed.mean());
  target::write(" instr, float: ");
  target::write_u(flt.mean());
  target::write(" instr, ratio ");
  bench::write_ratio(fixed.mean(), flt.mean());
  target::write("\n");
  target::write("range autopilot");
  bench::write_ranges(fixed, flt);
  target::write(", worst float-vs-fixed control difference ");
  target::write_u(static_cast<std::uint32_t>(worst * 1e6f));
  target::write("e-6, sizeof(fa::Autopilot) ");
  target::write_u(sizeof(fa::Autopilot));
  target::write("\n");
}

}  // namespace apbench
