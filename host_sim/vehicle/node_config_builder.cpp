// Scenario -> fnode::NodeConfig: see node_config_builder.hpp.
#include "vehicle/node_config_builder.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "fixed/host_convert.hpp"

namespace vehicle {

namespace {

const scenario::Vehicle& find(const scenario::Scenario& s, int id) {
  const auto i = s.index_of(id);
  if (!i) throw std::invalid_argument("vehicle id " + std::to_string(id) + " is not in scenario " + s.name);
  return s.vehicles[*i];
}

std::array<double, 2> offset_D(const scenario::Vehicle& v) { return {-v.slot.x, -v.slot.y}; }

}  // namespace

design::PhysicalParams physical_params(const scenario::Scenario& s, int id) {
  const scenario::Vehicle& v = find(s, id);
  design::PhysicalParams p;
  p.rate_hz = s.sim.control_rate_hz;
  p.law = s.law.type == scenario::LawType::rate_free ? fc::Law::RateFree : fc::Law::LeaderFollower;
  switch (s.estimator.type) {
    case scenario::EstimatorType::measured: p.rate_source = fc::RateSource::Measured; break;
    case scenario::EstimatorType::luenberger: p.rate_source = fc::RateSource::Luenberger; break;
    case scenario::EstimatorType::passive: p.rate_source = fc::RateSource::PassiveFilter; break;
  }
  p.lf = design::LfGains{v.gains.kp, v.gains.kv, v.gains.cp, v.gains.cv};
  p.ref_offset = offset_D(v);
  if (p.rate_source == fc::RateSource::Luenberger) {
    const auto& e = s.estimator;
    if (e.L && e.L->size() == 2) {
      p.luenberger = design::LuenbergerParams{(*e.L)[0], (*e.L)[1]};
    } else if (e.poles && e.poles->size() == 2) {
      const double p1 = (*e.poles)[0], p2 = (*e.poles)[1];
      p.luenberger = design::luenberger_for_poly(-(p1 + p2), p1 * p2, p.lf.kp + p.lf.cp);
    } else {
      throw std::invalid_argument("estimator: luenberger needs poles or L with two values");
    }
  }
  p.passive = design::PassiveParams{s.estimator.tau, s.estimator.k};
  p.rate_free = design::RateFreeParams{v.gains.tau1, v.gains.k1, v.gains.gamma};
  p.transform.a_max = s.limits.a_max;
  if (s.limits.omega_max > 0) p.transform.omega_max = s.limits.omega_max;
  p.transform.v_min = s.limits.v_min;
  p.transform.heading0 = v.initial.psi;
  return p;
}

fc::ReferenceConfig reference_config(const scenario::Scenario& s) {
  design::ReferenceParams r;
  r.x0 = {s.reference.p0.x, s.reference.p0.y};
  r.v0 = {s.reference.v0.x, s.reference.v0.y};
  r.a = {s.reference.a.x, s.reference.a.y};
  return design::make_reference(r, static_cast<unsigned>(s.sim.control_rate_hz));
}

std::uint32_t reference_check(const scenario::Scenario& s, proto::DevScale scale) {
  using fx::host::to_pos;
  using fx::host::to_q;
  proto::ReferenceDesc d;
  d.x0 = to_pos(s.reference.p0.x);
  d.y0 = to_pos(s.reference.p0.y);
  d.vx0 = to_q<16>(s.reference.v0.x);
  d.vy0 = to_q<16>(s.reference.v0.y);
  d.ax = to_q<16>(s.reference.a.x);
  d.ay = to_q<16>(s.reference.a.y);
  d.t0_tick = 0;
  d.period_us = static_cast<std::uint32_t>(std::lround(1e6 / s.sim.control_rate_hz));
  d.scale = scale;
  return proto::reference_check(d);
}

proto::DevScale deviation_scale(const scenario::Scenario& s) {
  // The velocity field must carry what the scenario's vehicles publish: the formation's
  // own deviations (within +-2 units/TU in every shipped scenario) plus the initial
  // rate-estimate error the estimator perturbation gives, up to 4.5 sigma (a 100-run
  // study draws 1000 of them: P(any beyond) ~ 0.7 %). Passive filter: the rate error is
  // c1 (tau / k) dphi ~ tau^2 / k dphi; Luenberger: the perturbation is the rate error.
  double sigma = 0;
  if (s.estimator.init_variance > 0) {
    const double sd = std::sqrt(s.estimator.init_variance);
    switch (s.estimator.type) {
      case scenario::EstimatorType::passive: sigma = s.estimator.tau * s.estimator.tau / s.estimator.k * sd; break;
      case scenario::EstimatorType::luenberger: sigma = sd; break;
      case scenario::EstimatorType::measured: break;
    }
  }
  if (sigma == 0) return proto::DevScale::nondimensional();  // 2^-14, 2^-13: +-1, +-2
  const double range = 2.0 + 4.5 * sigma;  // units/TU
  // The 15-bit field holds +-(2^14 - 1) 2^-f: f = 13 gives +-2.
  int f = 13;
  while (f > 0 && std::ldexp(16383.0, -f) < range) --f;
  return *proto::DevScale::make(14, f);
}

fc::ControllerInit controller_init(const scenario::Scenario& s, int id, const fc::ControllerConfig& c) {
  const scenario::Vehicle& v = find(s, id);
  const scenario::Vec2d dp = scenario::estimator_perturbation(s, id);
  fc::ControllerInit init;
  const double xd = v.initial.v * std::cos(v.initial.psi), yd = v.initial.v * std::sin(v.initial.psi);
  init.obs_v = {fx::host::to_q<16>(xd + dp.x), fx::host::to_q<16>(yd + dp.y)};
  if (c.rate_source == fc::RateSource::PassiveFilter) {
    const double dt = 1.0 / s.sim.control_rate_hz;
    const double tau = s.estimator.tau, k = s.estimator.k;
    // The documented start (docs/control.md): the steady state of the vehicle's own
    // initial motion at its first sample, plus the perturbation (tau / k) dphi.
    const double zx = design::passive_initial_z(c.passive, xd, s.reference.a.x, dt) + design::z_from_phi(dp.x, tau, k);
    const double zy = design::passive_initial_z(c.passive, yd, s.reference.a.y, dt) + design::z_from_phi(dp.y, tau, k);
    init.filt_z = {fx::host::to_pos(zx), fx::host::to_pos(zy)};
  }
  return init;
}

fnode::NodeConfig make_node_config(const scenario::Scenario& s, int id, const NodeTiming& timing) {
  const scenario::Vehicle& v = find(s, id);
  if (id < proto::min_vehicle || id > proto::max_vehicle) throw std::invalid_argument("vehicle id out of range 1..63");
  fnode::NodeConfig n;
  n.id = static_cast<std::uint8_t>(id);
  n.lead = v.lead ? static_cast<std::uint8_t>(*v.lead) : fnode::no_vehicle;
  if (v.lead && timing.substitute_lead_lead) {
    const scenario::Vehicle& l = find(s, *v.lead);
    if (l.lead) n.lead_lead = static_cast<std::uint8_t>(*l.lead);
  }
  n.controller = design::make_controller_config(physical_params(s, id));
  n.init = controller_init(s, id, n.controller);
  n.reference = reference_config(s);
  n.t0_tick = 0;
  n.scale = deviation_scale(s);
  n.ref_check = reference_check(s, n.scale);
  n.check_reference = timing.check_reference;
  n.lead_timeout_ticks = timing.lead_timeout_ticks;
  n.hold_ticks = timing.hold_ticks;
  n.blend_ticks = timing.blend_ticks;
  n.max_frame_age_ticks = timing.max_frame_age_ticks;
  n.check_frame_age = timing.check_frame_age;
  n.sensor_timeout_ticks = timing.sensor_timeout_ticks;
  const auto period_of = [&](double hz) {
    const long t = std::lround(s.sim.control_rate_hz / hz);
    return static_cast<std::uint32_t>(std::clamp<long>(t, 1, fnode::max_ticks_limit));
  };
  n.status_period_ticks = period_of(timing.status_hz);
  n.ref_check_period_ticks = period_of(timing.ref_check_hz);
  n.rx_budget = timing.rx_budget;
  n.auth.enabled = s.security.auth;  // [security] (docs/security.md)
  n.auth.session = static_cast<std::uint8_t>(s.security.session);
  n.auth.key = s.security.key;
  const fnode::NodeConfigError e = n.validate();
  if (e != fnode::NodeConfigError::ok) {
    throw std::invalid_argument(std::string("vehicle ") + std::to_string(id) + ": node configuration invalid: " +
                                fnode::to_string(e));
  }
  return n;
}

}  // namespace vehicle
