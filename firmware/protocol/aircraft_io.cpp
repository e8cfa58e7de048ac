// Encoders and decoders of aircraft_io.hpp (layouts there; gen_dbc.py has the same numbers).
#include "protocol/aircraft_io.hpp"

#include "protocol/bits.hpp"

namespace proto::air {
namespace {

using bits::get_s;
using bits::get_u;
using bits::put;
using bits::put_s;

inline constexpr unsigned seq_start = 60;

/// Code of pi at `frac` fraction bits, rounded up: the largest legal angle code.
constexpr std::int64_t pi_code(int frac) noexcept {
  // pi * 2^61 = 7244019458077122842.1 (exact to the integer); >> (61 - frac), rounded up.
  const std::uint64_t pi61 = 7244019458077122843u;
  const unsigned sh = static_cast<unsigned>(61 - frac);
  return static_cast<std::int64_t>((pi61 + ((std::uint64_t{1} << sh) - 1u)) >> sh);
}

/// A raw value with `from` fraction bits as a code with `to` (<= from) fraction bits,
/// rounded half up, clamped to [lo, hi]; sets `flag` in `clamped` when clamped.
constexpr std::int64_t to_code(std::int32_t raw, int from, int to, std::int64_t lo, std::int64_t hi, std::uint8_t flag,
                               std::uint8_t& clamped) noexcept {
  const int sh = from - to;
  const std::int64_t v = raw;
  const std::int64_t c = sh <= 0 ? v : (v >> sh) + ((v >> (sh - 1)) & 1);
  if (c > hi || c < lo) {
    clamped = static_cast<std::uint8_t>(clamped | flag);
    return c > hi ? hi : lo;
  }
  return c;
}

/// code * 2^(from - to) as the int32 raw value (fits: every field has len + shift <= 32).
constexpr std::int32_t from_code(std::int64_t code, int from, int to) noexcept {
  return static_cast<std::int32_t>(static_cast<std::uint32_t>(static_cast<std::uint64_t>(code) << (from - to)));
}

constexpr std::int64_t smax(unsigned len) noexcept { return (std::int64_t{1} << (len - 1u)) - 1; }

EncodeResult start(Kind k, std::uint8_t v) noexcept {
  EncodeResult r;
  const IdResult id = id_of(k, v);
  if (!id.ok) {
    r.status = EncodeStatus::bad_node;
    return r;
  }
  r.frame.id = id.id;
  r.frame.len = frame_length;
  return r;
}

EncodeResult finish(EncodeResult r, std::uint64_t w, std::uint8_t seq) noexcept {
  put(w, seq_start, seq_bits, seq & (seq_modulus - 1u));
  bits::store_le(w, r.frame.data, r.frame.len);
  return r;
}

DecodeStatus open(const hal::CanFrame& f, Kind k, std::uint8_t& v, std::uint64_t& w, std::uint8_t& seq) noexcept {
  if (f.extended || f.remote) return DecodeStatus::not_classical;
  if (f.id > 0x7FFu) return DecodeStatus::not_classical;
  const ParsedAirId p = parse_id(f.id, false);
  if (!p.ok) return DecodeStatus::unknown_id;
  if (p.kind != k) return DecodeStatus::wrong_kind;
  if (f.len != frame_length) return DecodeStatus::wrong_length;
  v = p.vehicle;
  w = bits::load_le(f.data, f.len);
  seq = static_cast<std::uint8_t>(get_u(w, seq_start, seq_bits));
  return DecodeStatus::ok;
}

/// Three signed fields of `len` bits at 0, len, 2 len.
template <typename T>
EncodeResult encode3(Kind k, std::uint8_t vehicle, std::uint8_t seq, const T& a, const T& b, const T& c, int to,
                     unsigned len, std::int64_t lim) noexcept {
  EncodeResult r = start(k, vehicle);
  if (!r.ok()) return r;
  std::uint64_t w = 0;
  const T* x[3] = {&a, &b, &c};
  for (unsigned i = 0; i < 3; ++i) {
    put_s(w, i * len, len, to_code(x[i]->raw, T::frac_bits, to, -lim, lim, static_cast<std::uint8_t>(1u << i), r.clamped));
  }
  return finish(r, w, seq);
}

template <typename T>
DecodeStatus decode3(const hal::CanFrame& f, Kind k, std::uint8_t& vehicle, std::uint8_t& seq, T& a, T& b, T& c,
                     int to, unsigned len, std::int64_t lim) noexcept {
  std::uint8_t v = 0, s = 0;
  std::uint64_t w = 0;
  const DecodeStatus st = open(f, k, v, w, s);
  if (st != DecodeStatus::ok) return st;
  std::int64_t code[3];
  for (unsigned i = 0; i < 3; ++i) {
    code[i] = get_s(w, i * len, len);
    if (code[i] < -lim || code[i] > lim) return DecodeStatus::out_of_range;
  }
  vehicle = v;
  seq = s;
  a = T::from_raw(from_code(code[0], T::frac_bits, to));
  b = T::from_raw(from_code(code[1], T::frac_bits, to));
  c = T::from_raw(from_code(code[2], T::frac_bits, to));
  return DecodeStatus::ok;
}

}  // namespace

EncodeResult encode(const Attitude& m) noexcept {
  return encode3(Kind::attitude, m.vehicle, m.seq, m.phi, m.theta, m.psi, att_frac, att_bits, pi_code(att_frac));
}
DecodeStatus decode(const hal::CanFrame& f, Attitude& out) noexcept {
  Attitude m;
  const DecodeStatus s = decode3(f, Kind::attitude, m.vehicle, m.seq, m.phi, m.theta, m.psi, att_frac, att_bits,
                                 pi_code(att_frac));
  if (s == DecodeStatus::ok) out = m;
  return s;
}

EncodeResult encode(const Rates& m) noexcept {
  return encode3(Kind::rates, m.vehicle, m.seq, m.p, m.q, m.r, rate_frac, rate_bits, smax(rate_bits));
}
DecodeStatus decode(const hal::CanFrame& f, Rates& out) noexcept {
  Rates m;
  const DecodeStatus s = decode3(f, Kind::rates, m.vehicle, m.seq, m.p, m.q, m.r, rate_frac, rate_bits, smax(rate_bits));
  if (s == DecodeStatus::ok) out = m;
  return s;
}

EncodeResult encode(const BodyVel& m) noexcept {
  return encode3(Kind::body_vel, m.vehicle, m.seq, m.u, m.v, m.w, vel_frac, vel_bits, smax(vel_bits));
}
DecodeStatus decode(const hal::CanFrame& f, BodyVel& out) noexcept {
  BodyVel m;
  const DecodeStatus s = decode3(f, Kind::body_vel, m.vehicle, m.seq, m.u, m.v, m.w, vel_frac, vel_bits, smax(vel_bits));
  if (s == DecodeStatus::ok) out = m;
  return s;
}

EncodeResult encode(const AltTrack& m) noexcept {
  EncodeResult r = start(Kind::alt_track, m.vehicle);
  if (!r.ok()) return r;
  std::uint64_t w = 0;
  put_s(w, 0, h_bits, to_code(m.h.raw, fx::Dist::frac_bits, h_frac, -smax(h_bits), smax(h_bits), 1u, r.clamped));
  put(w, h_bits, speed_bits,
      static_cast<std::uint64_t>(to_code(m.speed.raw, fx::Vel::frac_bits, speed_frac, 0,
                                         (std::int64_t{1} << speed_bits) - 1, 2u, r.clamped)));
  put_s(w, h_bits + speed_bits, course_bits,
        to_code(m.course.raw, fx::Angle::frac_bits, course_frac, -pi_code(course_frac), pi_code(course_frac), 4u, r.clamped));
  return finish(r, w, m.seq);
}

DecodeStatus decode(const hal::CanFrame& f, AltTrack& out) noexcept {
  std::uint8_t v = 0, seq = 0;
  std::uint64_t w = 0;
  const DecodeStatus st = open(f, Kind::alt_track, v, w, seq);
  if (st != DecodeStatus::ok) return st;
  const std::int64_t ch = get_s(w, 0, h_bits);
  const auto cs = static_cast<std::int64_t>(get_u(w, h_bits, speed_bits));
  const std::int64_t cc = get_s(w, h_bits + speed_bits, course_bits);
  if (ch < -smax(h_bits) || cc < -pi_code(course_frac) || cc > pi_code(course_frac)) return DecodeStatus::out_of_range;
  out.vehicle = v;
  out.seq = seq;
  out.h = fx::Dist::from_raw(from_code(ch, fx::Dist::frac_bits, h_frac));
  out.speed = fx::Vel::from_raw(from_code(cs, fx::Vel::frac_bits, speed_frac));
  out.course = fx::Angle::from_raw(from_code(cc, fx::Angle::frac_bits, course_frac));
  return DecodeStatus::ok;
}

EncodeResult encode(const Controls& m) noexcept {
  EncodeResult r = start(Kind::controls, m.vehicle);
  if (!r.ok()) return r;
  std::uint64_t w = 0;
  for (unsigned i = 0; i < 3; ++i) {
    put_s(w, i * surface_bits, surface_bits,
          to_code(m.surface[i].raw, fx::Angle::frac_bits, surface_frac, -smax(surface_bits), smax(surface_bits),
                  static_cast<std::uint8_t>(1u << i), r.clamped));
  }
  put(w, 3 * surface_bits, throttle_bits,
      static_cast<std::uint64_t>(to_code(m.throttle.raw, fx::Unit::frac_bits, throttle_frac, 0,
                                         std::int64_t{1} << throttle_frac, 8u, r.clamped)));
  return finish(r, w, m.seq);
}

DecodeStatus decode(const hal::CanFrame& f, Controls& out) noexcept {
  std::uint8_t v = 0, seq = 0;
  std::uint64_t w = 0;
  const DecodeStatus st = open(f, Kind::controls, v, w, seq);
  if (st != DecodeStatus::ok) return st;
  std::int64_t cs[3];
  for (unsigned i = 0; i < 3; ++i) {
    cs[i] = get_s(w, i * surface_bits, surface_bits);
    if (cs[i] < -smax(surface_bits)) return DecodeStatus::out_of_range;
  }
  const auto ct = static_cast<std::int64_t>(get_u(w, 3 * surface_bits, throttle_bits));
  if (ct > (std::int64_t{1} << throttle_frac) || get_u(w, 3 * surface_bits + throttle_bits, 2) != 0u) {
    return DecodeStatus::out_of_range;
  }
  out.vehicle = v;
  out.seq = seq;
  for (unsigned i = 0; i < 3; ++i) out.surface[i] = fx::Angle::from_raw(from_code(cs[i], fx::Angle::frac_bits, surface_frac));
  out.throttle = fx::Unit::from_raw(from_code(ct, fx::Unit::frac_bits, throttle_frac));
  return DecodeStatus::ok;
}

}  // namespace proto::air
