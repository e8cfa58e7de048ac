// The float vehicle step: see step_float.hpp. Plain single precision, as one would
// write it with an FPU: float divide and sqrtf (vdiv.f32 / vsqrt.f32 on the M4F,
// soft-float library calls on the M0+). Compiled with -fno-math-errno so sqrtf can be
// the instruction.
#include "step_float.hpp"

#include <cmath>
#include <cstdint>

#include "protocol/bits.hpp"

namespace fbench {

namespace {

float pow2f(int e) noexcept {
  float r = 1.0f;
  for (; e > 0; --e) r *= 2.0f;
  for (; e < 0; ++e) r *= 0.5f;
  return r;
}

/// v * 2^-frac. Through 32-bit halves: libgcc's int64 -> float conversion on ARMv6-M
/// goes through double, and this image uses single precision only.
float i64f(std::int64_t v, int frac) noexcept {
  float f = 0.0f;
  if (v >= INT32_MIN && v <= INT32_MAX) {
    f = static_cast<float>(static_cast<std::int32_t>(v));
  } else {
    f = static_cast<float>(static_cast<std::int32_t>(v >> 32)) * 4294967296.0f +
        static_cast<float>(static_cast<std::uint32_t>(v));
  }
  return f * pow2f(-frac);
}

float clampf(float v, float lim, std::uint8_t bit, std::uint8_t& flags) noexcept {
  if (v > lim) {
    flags = static_cast<std::uint8_t>(flags | bit);
    return lim;
  }
  if (v < -lim) {
    flags = static_cast<std::uint8_t>(flags | bit);
    return -lim;
  }
  return v;
}

/// Wire code of a value: round to the LSB, clamp to +-dev_limit.
std::int64_t to_code(float v, float inv_lsb) noexcept {
  constexpr auto lim = static_cast<float>(proto::dev_limit);
  float c = v * inv_lsb;
  if (c > lim) c = lim;
  if (c < -lim) c = -lim;
  return static_cast<std::int64_t>(static_cast<std::int32_t>(c + (c >= 0.0f ? 0.5f : -0.5f)));
}

}  // namespace

float q16(std::int32_t raw) noexcept { return static_cast<float>(raw) * (1.0f / 65536.0f); }
float q24(std::int32_t raw) noexcept { return static_cast<float>(raw) * (1.0f / 16777216.0f); }
float pos(fx::Pos p) noexcept { return i64f(p.raw, fx::Pos::frac_bits); }

FloatConfig make_config(const fc::ControllerConfig& c, const fc::ReferenceConfig& r, proto::DevScale sc,
                        std::uint8_t id, std::uint8_t lead_id, const std::array<fx::Dist, 2>& D_lead,
                        std::uint16_t lead_max_age) noexcept {
  FloatConfig f;
  f.law = c.law;
  f.rate_source = c.rate_source;
  f.lead_max_age = lead_max_age;
  f.dt = i64f(c.period.raw, 30);
  f.kp = q16(c.lf.kp.raw);
  f.kv = q16(c.lf.kv.raw);
  f.cp = q16(c.lf.cp.raw);
  f.cv = q16(c.lf.cv.raw);
  for (std::size_t a = 0; a < 2; ++a) {
    f.D[a] = q16(c.ref_offset[a].raw);
    f.D_lead[a] = q16(D_lead[a].raw);
    f.d[a] = f.D[a] - f.D_lead[a];
    const fc::RefAxisConfig& ra = r.axis[a];
    const auto R = static_cast<float>(r.rate_hz);
    f.ref_x0[a] = pos(ra.x0);
    f.ref_v0[a] = i64f(ra.v_tick, ra.v_frac) * R;
    f.ref_a[a] = i64f(ra.a_tick, ra.a_frac) * R * R;
  }
  f.l1 = i64f(c.luenberger.l1.raw, 30);
  f.l2 = i64f(c.luenberger.l2.raw, 20);
  f.h = i64f(c.luenberger.h.raw, 30);
  f.g = i64f(c.luenberger.g.raw, 30);
  f.alpha = i64f(c.passive.alpha.raw, 30);
  f.c1 = i64f(c.passive.c1.raw, 20);
  f.c2 = i64f(c.passive.c2.raw, 24);
  f.fb = i64f(c.rate_free.fb.raw, 30);
  f.gb = i64f(c.rate_free.gb.raw, 24);
  f.g_eps = q16(c.rate_free.g_eps.raw);
  f.g_beta = q16(c.rate_free.g_beta.raw);
  f.a_max = q16(c.transform.a_max.raw);
  f.omega_max = q24(c.transform.omega_max.raw);
  f.v_min = q16(c.transform.v_min.raw);
  f.c0 = i64f(c.transform.c0.raw, 30);
  f.s0 = i64f(c.transform.s0.raw, 30);
  f.id = id;
  f.lead_id = lead_id;
  f.pos_lsb = pow2f(-sc.pos_frac());
  f.vel_lsb = pow2f(-sc.vel_frac());
  f.pos_inv = pow2f(sc.pos_frac());
  f.vel_inv = pow2f(sc.vel_frac());
  return f;
}

void reset(const FloatConfig& c, FloatState& s, const fc::ControllerInit& init, float x0, float y0) noexcept {
  const float p0[2] = {x0, y0};
  for (std::size_t a = 0; a < 2; ++a) {
    s.obs_p[a] = p0[a] + pos(init.obs_p[a]);
    s.obs_v[a] = q16(init.obs_v[a].raw);
    s.z[a] = p0[a] + pos(init.filt_z[a]);
    s.beta[a] = q16(init.beta[a].raw);
  }
  s.c = c.c0;
  s.s = c.s0;
}

FloatOut step(const FloatConfig& c, FloatState& s, hal::CanPort& port, std::uint32_t tick, float x, float y,
              float vx, float vy) noexcept {
  FloatOut out;
  // reference at this tick
  const float t = static_cast<float>(tick) * c.dt;
  float rp[2], rv[2], ra[2];
  for (int a = 0; a < 2; ++a) {
    rp[a] = c.ref_x0[a] + c.ref_v0[a] * t + 0.5f * c.ref_a[a] * t * t;
    rv[a] = c.ref_v0[a] + c.ref_a[a] * t;
    ra[a] = c.ref_a[a];
  }

  // the lead's frame: identifier, length, fields (the protocol's integer checks)
  bool lead_ok = false;
  float lp[2]{}, lv[2]{};
  std::uint32_t age = 0;
  hal::CanFrame f;
  if (port.receive(f) == hal::CanStatus::ok &&
      proto::check_frame(f, proto::Kind::state_dev) == proto::DecodeStatus::ok &&
      (f.id & ((1u << proto::node_bits) - 1u)) == c.lead_id) {
    const std::uint64_t w = proto::bits::load_le(f.data, f.len);
    const std::int64_t na = -proto::dev_limit - 1;
    const std::int64_t cx = proto::bits::get_s(w, 0, proto::dev_bits);
    const std::int64_t cy = proto::bits::get_s(w, 15, proto::dev_bits);
    const std::int64_t cvx = proto::bits::get_s(w, 30, proto::dev_bits);
    const std::int64_t cvy = proto::bits::get_s(w, 45, proto::dev_bits);
    const auto seq = static_cast<std::uint32_t>(proto::bits::get_u(w, 60, proto::seq_bits));
    age = (tick - seq) & (proto::seq_modulus - 1u);
    if (age == proto::seq_modulus - 1u) age = 0;
    if (cx != na && cy != na && (cvx == na) == (cvy == na) && age <= c.lead_max_age) {
      const bool has_v = cvx != na;
      lp[0] = rp[0] - c.D_lead[0] + static_cast<float>(static_cast<std::int32_t>(cx)) * c.pos_lsb;
      lp[1] = rp[1] - c.D_lead[1] + static_cast<float>(static_cast<std::int32_t>(cy)) * c.pos_lsb;
      lv[0] = rv[0] + (has_v ? static_cast<float>(static_cast<std::int32_t>(cvx)) * c.vel_lsb : 0.0f);
      lv[1] = rv[1] + (has_v ? static_cast<float>(static_cast<std::int32_t>(cvy)) * c.vel_lsb : 0.0f);
      lead_ok = true;
    }
  }
  if (!lead_ok) out.flags |= kLeadSubstituted;

  // rate source and law per axis
  const float p[2] = {x, y};
  const float vm[2] = {vx, vy};
  float rate[2], cmd[2];
  for (int a = 0; a < 2; ++a) {
    switch (c.rate_source) {
      case fc::RateSource::Measured: rate[a] = vm[a]; break;
      case fc::RateSource::Luenberger: rate[a] = s.obs_v[a]; break;
      case fc::RateSource::PassiveFilter:
        s.z[a] += c.alpha * (p[a] - s.z[a]);
        rate[a] = c.c1 * (p[a] - s.z[a]) + c.c2 * ra[a];
        break;
    }
    if (c.law == fc::Law::LeaderFollower) {
      float xl = rp[a] - c.D_lead[a], vl = rv[a];
      if (lead_ok) {
        const float T = static_cast<float>(age) * c.dt;
        xl = lp[a] + lv[a] * T + 0.5f * ra[a] * T * T;
        vl = lv[a] + ra[a] * T;
      }
      cmd[a] = c.kp * (xl - c.d[a] - p[a]) + c.kv * (vl - rate[a]) + c.cp * (rp[a] - c.D[a] - p[a]) +
               c.cv * (rv[a] - rate[a]) + ra[a];
    } else {
      const float eps = rp[a] - c.D[a] - p[a];
      cmd[a] = c.g_eps * eps - c.g_beta * s.beta[a] + ra[a];
      s.beta[a] = c.fb * s.beta[a] + c.gb * eps;
    }
  }

  // flatness transform with limits
  const float v2 = rate[0] * rate[0] + rate[1] * rate[1];
  float v = c.v_min;
  if (v2 >= c.v_min * c.v_min && v2 > 0.0f) {
    v = std::sqrt(v2);
    s.c = rate[0] / v;
    s.s = rate[1] / v;
  } else {
    out.flags |= fc::kLowSpeed;
  }
  const float u = cmd[0], wv = cmd[1];
  const float vdot = clampf(s.c * u + s.s * wv, c.a_max, fc::kAccelLimited, out.flags);
  const float om = clampf((s.c * wv - s.s * u) / v, c.omega_max, fc::kOmegaLimited, out.flags);
  out.u = u;
  out.w = wv;
  out.v_dot = vdot;
  out.omega = om;

  // observer update with the applied input
  if (c.rate_source == fc::RateSource::Luenberger) {
    float ue = u, we = wv;
    if ((out.flags & (fc::kAccelLimited | fc::kOmegaLimited)) != 0) {
      const float a_lat = v * om;
      ue = s.c * vdot - s.s * a_lat;
      we = s.s * vdot + s.c * a_lat;
    }
    const float in[2] = {ue, we};
    for (int a = 0; a < 2; ++a) {
      const float innov = p[a] - s.obs_p[a];
      s.obs_p[a] += c.h * s.obs_v[a] + c.g * in[a] + c.l1 * innov;
      s.obs_v[a] += c.h * in[a] + c.l2 * innov;
    }
  }

  // the own state frame
  out.pub_x = x;
  out.pub_y = y;
  out.pub_vx = rate[0];
  out.pub_vy = rate[1];
  const proto::IdResult id = proto::id_of(proto::Kind::state_dev, c.id);
  if (id.ok) {
    const float ip = c.pos_inv, iv = c.vel_inv;
    std::uint64_t w = 0;
    proto::bits::put_s(w, 0, proto::dev_bits, to_code(x - (rp[0] - c.D[0]), ip));
    proto::bits::put_s(w, 15, proto::dev_bits, to_code(y - (rp[1] - c.D[1]), ip));
    proto::bits::put_s(w, 30, proto::dev_bits, to_code(rate[0] - rv[0], iv));
    proto::bits::put_s(w, 45, proto::dev_bits, to_code(rate[1] - rv[1], iv));
    proto::bits::put(w, 60, proto::seq_bits, tick & (proto::seq_modulus - 1u));
    hal::CanFrame o;
    o.id = id.id;
    o.len = proto::frame_length(proto::Kind::state_dev);
    proto::bits::store_le(w, o.data, o.len);
    static_cast<void>(port.send(o));
  }
  return out;
}

}  // namespace fbench
