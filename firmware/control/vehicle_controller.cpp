// VehicleController: see vehicle_controller.hpp and docs/control.md.
#include "control/vehicle_controller.hpp"

namespace fc {

ConfigError ControllerConfig::validate() const noexcept {
  if (static_cast<std::uint8_t>(law) > 1 || static_cast<std::uint8_t>(rate_source) > 2 ||
      static_cast<std::uint8_t>(lead_source) > 1) {
    return ConfigError::BadEnum;
  }
  if (rate_hz < 1 || rate_hz > 10000) return ConfigError::RateOutOfRange;
  if (period.raw <= 0) return ConfigError::BadPeriod;
  if (transform.a_max.raw <= 0 || transform.omega_max.raw <= 0 || transform.v_min.raw <= 0) return ConfigError::BadLimits;
  {
    const std::int64_t c = transform.c0.raw, s = transform.s0.raw;
    const std::int64_t n2 = fx::shift_round64(c * c + s * s, 30);  // Q30
    const std::int64_t tol = 1074;                                   // 1e-6 in Q30
    if (n2 - (std::int64_t{1} << 30) > tol || (std::int64_t{1} << 30) - n2 > tol) return ConfigError::BadDirection;
  }
  if (rate_source == RateSource::Luenberger && (luenberger.h.raw <= 0 || luenberger.g.raw <= 0)) {
    return ConfigError::BadLuenberger;
  }
  if (rate_source == RateSource::PassiveFilter &&
      (passive.alpha.raw <= 0 || passive.alpha > fx::Coef::one() || passive.c1.raw <= 0)) {
    return ConfigError::BadPassive;
  }
  if (law == Law::RateFree && (rate_free.fb.raw <= 0 || !(rate_free.fb < fx::Coef::one()))) {
    return ConfigError::BadRateFree;
  }
  return ConfigError::Ok;
}

AxisState VehicleController::extrapolate(AxisState s, fx::Accel a, std::uint32_t age, fx::Coef period) noexcept {
  if (age == 0) return s;
  const std::int64_t T = static_cast<std::int64_t>(age) * period.raw;            // Q30, < 2^62
  const std::int64_t aT = detail::mul_shift32(T, a.raw, 30);                        // Q16
  const std::int64_t dp = fx::add_sat64(detail::mul_shift32(T, s.v.raw, 14),       // v T in Q32
                                        detail::mul_shift(aT, T, 15));            // Q16*Q30 = Q46 -> Q32, /2
  s.p = s.p.plus(fx::Pos::from_raw(dp));
  s.v = s.v + fx::Vel::from_raw(fx::sat32(aT));
  return s;
}

ConfigError VehicleController::configure(const ControllerConfig& cfg, const ControllerInit& init) noexcept {
  const ConfigError e = cfg.validate();
  if (e != ConfigError::Ok) return e;
  lf_ = LeaderFollowerLaw(cfg.lf);
  obs_coef_ = cfg.luenberger;
  pf_coef_ = cfg.passive;
  rf_coef_ = cfg.rate_free;
  for (std::size_t a = 0; a < 2; ++a) {
    D_[a] = cfg.ref_offset[a];
    d_[a] = cfg.lead_offset[a];
    D_lead_[a] = cfg.ref_offset[a] - cfg.lead_offset[a];
  }
  tf_ = FlatnessTransform(cfg.transform);
  law_ = cfg.law;
  rate_source_ = cfg.rate_source;
  lead_source_ = cfg.lead_source;
  period_ = cfg.period;
  lead_max_age_ = cfg.lead_max_age;
  configured_ = true;
  reset(init);
  return ConfigError::Ok;
}

void VehicleController::reset(const ControllerInit& init) noexcept {
  for (std::size_t a = 0; a < 2; ++a) {
    obs_[a].reset(init.obs_p[a], init.obs_v[a]);
    pf_[a].reset(init.filt_z[a]);
    rf_[a].reset(init.beta[a]);
  }
  tf_.reset();
}

ControllerOutput VehicleController::step(const ControllerInput& in) noexcept {
  ControllerOutput out;
  out.tick = in.tick;
  if (!configured_) {
    out.flags = kUnconfigured;
    return out;
  }
  const std::array<fx::Pos, 2> pos{in.x, in.y};
  const std::array<fx::Vel, 2> vel_meas{in.vx, in.vy};
  const std::array<fx::Pos, 2> lead_p{in.lead.x, in.lead.y};
  const std::array<fx::Vel, 2> lead_v{in.lead.vx, in.lead.vy};
  std::array<fx::Vel, 2> rate{};
  std::array<fx::Accel, 2> cmd{};
  const std::uint32_t age = in.tick - in.lead.tick;  // modulo 2^32: wrap-safe
  const bool substitute = lead_source_ == LeadSource::Vehicle && (!in.lead_valid || age > lead_max_age_);
  if (substitute) out.flags |= kLeadSubstituted;

  for (std::size_t a = 0; a < 2; ++a) {
    const RefAxisSample& ref = in.ref.axis[a];
    switch (rate_source_) {
      case RateSource::Measured: rate[a] = vel_meas[a]; break;
      case RateSource::Luenberger: rate[a] = obs_[a].rate(); break;
      case RateSource::PassiveFilter: rate[a] = pf_[a].step(pf_coef_, pos[a], ref.a); break;
    }
    if (law_ == Law::LeaderFollower) {
      AxisState lead{};
      if (lead_source_ == LeadSource::Vehicle && !substitute) {
        lead = extrapolate(AxisState{lead_p[a], lead_v[a]}, ref.a, age, period_);
      }
      if (lead_source_ == LeadSource::Reference) {
        lead = AxisState{ref.p, ref.v};
      } else if (substitute) {
        lead = AxisState{ref.p.plus(-D_lead_[a]), ref.v};
      }
      cmd[a] = lf_.step(ref, D_[a], d_[a], AxisState{pos[a], rate[a]}, lead);
    } else {
      cmd[a] = rf_[a].step(rf_coef_, D_[a], ref, pos[a]);
    }
  }

  const TransformResult tr = tf_.step(cmd[0], cmd[1], rate[0], rate[1]);
  out.u = cmd[0];
  out.w = cmd[1];
  out.v_dot = tr.v_dot;
  out.omega = tr.omega;
  out.flags |= tr.flags;

  if (rate_source_ == RateSource::Luenberger) {
    fx::Accel ue = cmd[0], we = cmd[1];
    if ((tr.flags & (kAccelLimited | kOmegaLimited)) != 0) FlatnessTransform::effective_input(tr, ue, we);
    obs_[0].update(obs_coef_, in.x, ue);
    obs_[1].update(obs_coef_, in.y, we);
  }
  out.publish = VehicleState{in.x, in.y, rate[0], rate[1], in.tick};
  return out;
}

}  // namespace fc
