// SlotTrajectory (firmware/control/slot.hpp): the incremental recurrence against its own
// closed form (bit for bit, any call order, across the 32-bit tick wrap), the closed
// form against an independent __int128 model of the 128-bit arithmetic, and the slot
// against fc::reference_axis minus D and against the exact value of the polynomial.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <random>
#include <vector>

#include "control/reference.hpp"
#include "control/slot.hpp"
#include "design/design.hpp"
#include "fixed/host_convert.hpp"
#include "seed.hpp"

// CppUTest last: its leak-detector macros must not see the standard headers.
#include <CppUTest/TestHarness.h>

namespace {

// GCC's 128-bit integers: the independent oracle (host only).
__extension__ typedef __int128 i128;
__extension__ typedef unsigned __int128 u128;

bool same(const fc::SlotSample& a, const fc::SlotSample& b) {
  for (std::size_t i = 0; i < 2; ++i) {
    if (a.axis[i].p != b.axis[i].p || a.axis[i].v != b.axis[i].v || a.axis[i].a != b.axis[i].a) return false;
  }
  return true;
}

/// A random configuration over the whole validated range (the 96-bit arithmetic is
/// modulo 2^96, so the recurrence equals the closed form for every input, in range or
/// not): full-range x0, mantissas up to the 2^62 limit, every fraction count, every rate.
fc::ReferenceConfig random_config(std::mt19937_64& rng) {
  constexpr std::int64_t lim = (std::int64_t{1} << 62) - 1;
  fc::ReferenceConfig cfg;
  cfg.rate_hz = 1 + static_cast<std::uint32_t>(rng() % 10000);
  for (auto& a : cfg.axis) {
    a.x0 = fx::Pos::from_raw(static_cast<std::int64_t>(rng()) >> (rng() % 8));
    const int kind = static_cast<int>(rng() % 4);  // 0: constant axis, 3: extreme mantissas
    a.v_tick = kind == 0 ? 0 : (kind == 3 ? (rng() % 2 ? lim : -lim) : static_cast<std::int64_t>(rng()) >> (2 + rng() % 40));
    a.a_tick = kind == 0 ? 0 : (kind == 3 ? (rng() % 2 ? lim : -lim) : static_cast<std::int64_t>(rng()) >> (2 + rng() % 40));
    a.v_frac = static_cast<std::int8_t>(32 + rng() % 89);
    a.a_frac = static_cast<std::int8_t>(32 + rng() % 89);
  }
  return cfg;
}

std::array<fx::Dist, 2> random_offset(std::mt19937_64& rng) {
  return {fx::Dist::from_raw(static_cast<std::int32_t>(static_cast<std::uint32_t>(rng()))),
          fx::Dist::from_raw(static_cast<std::int32_t>(static_cast<std::uint32_t>(rng())) >> (rng() % 31))};
}

// ------------------------------------------------------------------ __int128 model

/// v 2^s modulo 2^128, round half up for s < 0: floor((v + 2^(r-1)) / 2^r).
u128 model_fix(std::int64_t v, int s) {
  if (s >= 0) return static_cast<u128>(static_cast<i128>(v)) << s;
  const int r = -s;
  const i128 x = (static_cast<i128>(v) + (static_cast<i128>(1) << (r - 1))) >> r;  // arithmetic: floor
  return static_cast<u128>(x);
}
/// The low 96 bits of x as a signed value (two's complement, bit 95 the sign).
i128 sign96(u128 x) { return static_cast<i128>(x << 32) >> 32; }
/// x / 2^k rounded half up (floor of x / 2^k plus bit k - 1), on the signed value.
i128 round_shift(i128 x, int k) { return (x >> k) + ((x >> (k - 1)) & 1); }

struct ModelAxis {
  std::int64_t p;
  std::int32_t v, a;
};
std::int32_t sat32_128(i128 v) { return v > INT32_MAX ? INT32_MAX : (v < INT32_MIN ? INT32_MIN : static_cast<std::int32_t>(v)); }

/// As slot.hpp specifies it: S(n) = (x0 - D) + V n + H n^2 with 96 fraction bits modulo
/// 2^128 (unsigned __int128 arithmetic), a = 2 H R^2, each rounded half up once; the
/// rate from R V and 2 H R rounded half up to 64 fraction bits, W(n) = R V + 2 H R n
/// modulo 2^96, rounded half up to Q15.16 and saturated.
ModelAxis model(const fc::RefAxisConfig& c, std::uint32_t R, fx::Dist D, std::uint32_t n) {
  const u128 P0 = model_fix(c.x0.raw, 64) - model_fix(D.raw, 80);
  const u128 V = model_fix(c.v_tick, 96 - c.v_frac), H = model_fix(c.a_tick, 95 - c.a_frac);
  const u128 N = n;
  const auto S = static_cast<i128>(P0 + V * N + H * (N * N));
  const auto A = static_cast<i128>(H * (2u * static_cast<u128>(R) * R));
  // to 64 fraction bits: floor(x / 2^32) + bit 31, modulo 2^96 (on the bits, as the code)
  auto q64 = [](u128 x) { return (x >> 32) + ((x >> 31) & 1u); };
  const u128 W = q64(V * R) + q64(H * (2u * static_cast<u128>(R))) * N;  // modulo 2^96 below
  const i128 Ws = sign96(W);
  return ModelAxis{static_cast<std::int64_t>(round_shift(S, 64)), sat32_128(round_shift(Ws, 48)),
                   sat32_128(round_shift(A, 80))};
}

// ------------------------------------------------------------------ exact value

/// The exact slot x0 - D + V n + A n^2 / 2 of the host's configuration (V, A with up to
/// 120 fraction bits, no 64-bit conversion) in LSB of fx::Pos (2^-32 units): integer
/// part exact in __int128, fractional parts (< 1 each) in long double.
struct Exact {
  i128 whole;
  long double frac;  // in [0, 2)
};
Exact exact_lsb(const fc::RefAxisConfig& c, fx::Dist D, std::uint32_t n) {
  const i128 pv = static_cast<i128>(c.v_tick) * n;                                   // < 2^94
  const i128 pa = static_cast<i128>(c.a_tick) * static_cast<i128>(std::uint64_t{n} * n);  // < 2^126
  const int sv = c.v_frac - 32, sa = c.a_frac + 1 - 32;  // >= 0, >= 1
  const i128 iv = pv >> sv, ia = pa >> sa;               // floor
  const long double fv = std::ldexp(static_cast<long double>(pv - (iv << sv)), -sv);
  const long double fa = std::ldexp(static_cast<long double>(pa - (ia << sa)), -sa);
  return Exact{static_cast<i128>(c.x0.raw) - static_cast<i128>(D.raw) * 65536 + iv + ia, fv + fa};
}
/// The exact rate (V + A n) R of the host's configuration in LSB of Q15.16.
Exact exact_rate_lsb(const fc::RefAxisConfig& c, std::uint32_t R, std::uint32_t n) {
  const i128 pv = static_cast<i128>(c.v_tick) * R;                   // < 2^76
  const i128 pa = static_cast<i128>(c.a_tick) * (std::uint64_t{n} * R);  // < 2^108
  const int sv = c.v_frac - 16, sa = c.a_frac - 16;                  // >= 16
  const i128 iv = pv >> sv, ia = pa >> sa;
  const long double fv = std::ldexp(static_cast<long double>(pv - (iv << sv)), -sv);
  const long double fa = std::ldexp(static_cast<long double>(pa - (ia << sa)), -sa);
  return Exact{iv + ia, fv + fa};
}
/// got - exact in LSB.
long double error_lsb(std::int64_t got, const Exact& e) {
  return static_cast<long double>(static_cast<i128>(got) - e.whole) - e.frac;
}

}  // namespace

TEST_GROUP(Slot){};

// The recurrence (sample() at consecutive ticks: three 96-bit additions) equals the
// closed form bit for bit: long consecutive runs from random starting ticks, repeats,
// random jumps forward and backward and to anywhere, runs across the 32-bit wrap
// (0xFFFFFFFF, then 0: the closed form at 0), random configurations over the whole
// validated range. The closed form of a second, never sampled instance must agree too
// (it does not depend on the sampling history).
TEST(Slot, RecurrenceEqualsClosedFormBitForBit) {
  std::mt19937_64 rng(control_test::test_seed("Slot.RecurrenceEqualsClosedFormBitForBit"));
  long samples = 0, consecutive = 0, wraps = 0;
  for (int i = 0; i < 160; ++i) {
    const fc::ReferenceConfig cfg = random_config(rng);  // outlives both trajectories
    const std::array<fx::Dist, 2> D = random_offset(rng);
    fc::SlotTrajectory s, fresh;
    CHECK(s.configure(cfg, D) == fc::ReferenceError::Ok);
    CHECK(fresh.configure(cfg, D) == fc::ReferenceError::Ok);
    std::uint32_t n = static_cast<std::uint32_t>(rng());
    if (i % 8 == 0) n = 0xFFFFFFFFu - static_cast<std::uint32_t>(rng() % 3000);  // runs across the wrap
    if (i % 8 == 1) n = static_cast<std::uint32_t>(rng() % 1000);
    const int steps = i < 4 ? 250000 : 5000;  // a few very long consecutive runs
    for (int k = 0; k < steps; ++k) {
      const fc::SlotSample got = s.sample(n);
      const fc::SlotSample want = s.closed_form(n);
      if (!same(got, want)) {
        std::printf("\n  slot recurrence != closed form: config %d, tick %u (step %d)", i, n, k);
        FAIL("recurrence differs from the closed form");
      }
      if (k % 64 == 0) CHECK(same(fresh.closed_form(n), want));
      ++samples;
      // consecutive only: the very long runs, and the runs started next to the wrap until
      // they have crossed it
      const bool run = i < 4 || (i % 8 == 0 && k < 3100);
      const int op = run ? 0 : static_cast<int>(rng() % 20);
      const std::uint32_t prev = n;
      if (op < 16) {
        ++n;  // the normal case
        ++consecutive;
      } else if (op == 16) {
        // the same tick again
      } else if (op == 17) {
        n += static_cast<std::uint32_t>(1 + rng() % 100000);  // forward jump
      } else if (op == 18) {
        n -= static_cast<std::uint32_t>(1 + rng() % 100000);  // backward jump
      } else {
        n = static_cast<std::uint32_t>(rng());
      }
      wraps += (prev == 0xFFFFFFFFu && n == 0u) ? 1 : 0;
    }
  }
  // The wrap explicitly: 0xFFFFFFFF, then 0 and 1 (the recurrence resumes after it).
  const fc::ReferenceConfig cfg = random_config(rng);
  fc::SlotTrajectory s;
  CHECK(s.configure(cfg, random_offset(rng)) == fc::ReferenceError::Ok);
  for (std::uint32_t n : {0xFFFFFFFEu, 0xFFFFFFFFu, 0u, 1u, 2u}) CHECK(same(s.sample(n), s.closed_form(n)));
  std::printf("\n  slot: %ld samples (%ld consecutive), %ld runs across the tick wrap\n", samples, consecutive, wraps);
  CHECK(wraps >= 20);  // every run started next to the wrap crossed it
}

// The closed form against an independent model of its arithmetic: the same polynomial
// modulo 2^128 in (unsigned) __int128, the conversions of x0, D, V, H to 96 fraction
// bits written as floor((v + 2^(r-1)) / 2^r), the rate W with 64 fraction bits modulo
// 2^96 (slot.hpp), each output rounded half up once (and the rates saturated to Q15.16). Bit for bit, over random configurations of the whole
// validated range and random ticks, and the ticks next to 0 and 2^32 - 1; sample() at a
// jump must give the same.
TEST(Slot, ClosedFormEqualsInt128Model) {
  std::mt19937_64 rng(control_test::test_seed("Slot.ClosedFormEqualsInt128Model"));
  for (int i = 0; i < 2000; ++i) {
    const fc::ReferenceConfig cfg = random_config(rng);
    const std::array<fx::Dist, 2> D = random_offset(rng);
    fc::SlotTrajectory s;
    CHECK(s.configure(cfg, D) == fc::ReferenceError::Ok);
    for (int k = 0; k < 100; ++k) {
      std::uint32_t n = static_cast<std::uint32_t>(rng());
      if (k < 3) n = static_cast<std::uint32_t>(k);
      if (k >= 3 && k < 6) n = 0xFFFFFFFFu - static_cast<std::uint32_t>(k - 3);
      const fc::SlotSample got = k % 2 ? s.closed_form(n) : s.sample(n);
      for (std::size_t a = 0; a < 2; ++a) {
        const ModelAxis m = model(cfg.axis[a], cfg.rate_hz, D[a], n);
        if (got.axis[a].p.raw != m.p || got.axis[a].v.raw != m.v || got.axis[a].a.raw != m.a) {
          std::printf("\n  slot vs model: config %d axis %zu tick %u: p %lld / %lld, v %d / %d, a %d / %d", i, a, n,
                      static_cast<long long>(got.axis[a].p.raw), static_cast<long long>(m.p), got.axis[a].v.raw, m.v,
                      got.axis[a].a.raw, m.a);
        }
        CHECK_EQUAL(m.p, got.axis[a].p.raw);
        CHECK_EQUAL(m.v, got.axis[a].v.raw);
        CHECK_EQUAL(m.a, got.axis[a].a.raw);
      }
    }
  }
}

namespace {

/// Random physical references (design::make_reference) that stay inside the slot's
/// documented range up to tick n_max: |S| < 2^31 units, |v_r| < 2^15.
struct RefCase {
  fc::ReferenceConfig cfg;
  std::array<fx::Dist, 2> D;
};
RefCase random_reference(std::mt19937_64& rng, std::uint32_t n_max) {
  std::uniform_real_distribution<double> u1(-1, 1);
  const auto R = static_cast<unsigned>(1 + rng() % 10000);
  const double tmax = static_cast<double>(n_max) / R + 1;
  const double xmax = 1e6, vmax = std::min(1e4, 5e8 / tmax), amax = std::min({1e3, 1e4 / tmax, 1e9 / (tmax * tmax)});
  // some axes at rest or without acceleration (exact conversions), most with both
  const int kind = static_cast<int>(rng() % 5);
  design::ReferenceParams p{{xmax * u1(rng), xmax * u1(rng)},
                            {kind == 0 ? 0.0 : vmax * u1(rng), vmax * u1(rng)},
                            {kind <= 1 ? 0.0 : amax * u1(rng), amax * u1(rng)}};
  return RefCase{design::make_reference(p, R), {fx::host::to_q<16>(100 * u1(rng)), fx::host::to_q<16>(100 * u1(rng))}};
}

struct Maxima {
  std::int64_t dp{0};            // |slot - (reference_axis - D)|, LSB of Pos
  std::int32_t dv{0}, da{0};     // LSB of Q16
  long double slot_exact{0};     // |slot - exact| in LSB
  long double slot_excess{0};    // |slot - exact| - (1/2 + 2^-33 (n + n^2)) (<= 0 required)
  long double ref_exact{0};      // |reference_axis - exact| in LSB
  long double v_slot_exact{0};   // |slot v - exact| in LSB of Q16
  long double v_ref_exact{0};    // |reference_axis v - exact| in LSB of Q16
  std::uint32_t n_dp{0};
  long cases_dp_over_1{0};
  long samples{0};
  long cases_dv_over_1{0};
  char example[600]{};    // the largest position difference: configuration, tick, values
  char example_v[600]{};  // the largest rate difference
};

void compare(const RefCase& c, fc::SlotTrajectory& s, std::uint32_t n, bool jump, Maxima& m) {
  const fc::SlotSample got = jump ? s.closed_form(n) : s.sample(n);
  for (std::size_t a = 0; a < 2; ++a) {
    const fc::RefAxisSample r = fc::reference_axis(c.cfg.axis[a], c.cfg.rate_hz, n);
    const fx::Pos want = r.p.plus(-c.D[a]);
    const std::int64_t dp = got.axis[a].p.raw - want.raw;
    const std::int32_t dv = got.axis[a].v.raw - r.v.raw, da = got.axis[a].a.raw - r.a.raw;
    const Exact e = exact_lsb(c.cfg.axis[a], c.D[a], n);
    if (std::llabs(dp) > m.dp) {
      m.dp = std::llabs(dp);
      m.n_dp = n;
      const fc::RefAxisConfig& k = c.cfg.axis[a];
      std::snprintf(m.example, sizeof m.example,
                    "rate_hz %u, axis %zu: x0.raw %lld, v_tick %lld, v_frac %d, a_tick %lld, a_frac %d, D.raw %d; "
                    "tick %u: slot p.raw %lld, reference_axis(p) - D raw %lld (difference %lld LSB), exact value "
                    "%.3Lf LSB from the slot",
                    c.cfg.rate_hz, a, static_cast<long long>(k.x0.raw), static_cast<long long>(k.v_tick), k.v_frac,
                    static_cast<long long>(k.a_tick), k.a_frac, c.D[a].raw, n,
                    static_cast<long long>(got.axis[a].p.raw), static_cast<long long>(want.raw),
                    static_cast<long long>(dp), -error_lsb(got.axis[a].p.raw, e));
    }
    ++m.samples;
    m.cases_dp_over_1 += std::llabs(dp) > 1 ? 1 : 0;
    // the exact decomposition: slot within 1/2 LSB + the 64-bit conversion bound of
    // slot.hpp (|dV|, |dH| <= 2^-65 units: 2^-33 (n + n^2) LSB), reference_axis within
    // 1 LSB (two terms rounded half an LSB each, reference.hpp)
    const long double es = std::fabs(error_lsb(got.axis[a].p.raw, e));
    const long double er = std::fabs(error_lsb(want.raw, e));
    const long double nn = static_cast<long double>(n);
    const long double bound = 0.5L + std::ldexp(nn + nn * nn, -33) + 1e-9L;
    m.slot_exact = std::max(m.slot_exact, es);
    m.slot_excess = std::max(m.slot_excess, es - bound);
    m.ref_exact = std::max(m.ref_exact, er);
    CHECK(es <= bound);
    CHECK(er <= 1.0L + 1e-9L);
    // The rate: the slot's W rounds R V and 2 H R to 48 fraction bits (2^-49 units, the
    // latter accumulating n times) on top of the 64-bit conversion (R |dV| + 2 R n |dH|,
    // 2^-65 each) and its one final rounding (1/2 LSB): in LSB of Q16
    //   |v - exact| <= 1/2 + 2^-33 (1 + n) + R 2^-49 (1 + 2 n);
    // reference_axis: two terms rounded half an LSB each (<= 1 LSB).
    const Exact ev = exact_rate_lsb(c.cfg.axis[a], c.cfg.rate_hz, n);
    const long double vs = std::fabs(error_lsb(got.axis[a].v.raw, ev)), vr = std::fabs(error_lsb(r.v.raw, ev));
    const long double Rl = c.cfg.rate_hz;
    m.v_slot_exact = std::max(m.v_slot_exact, vs);
    m.v_ref_exact = std::max(m.v_ref_exact, vr);
    CHECK(vs <= 0.5L + std::ldexp(1 + nn, -33) + Rl * std::ldexp(1 + 2 * nn, -49) + 1e-9L);
    CHECK(vr <= 1.0L + 1e-9L);
    // slot.hpp: within 1 LSB of reference_axis (rates and acceleration; a_r is one
    // rounding of (nearly) the same value in both): checked on the maxima at the end
    if (std::abs(dv) > m.dv) {
      const fc::RefAxisConfig& k = c.cfg.axis[a];
      std::snprintf(m.example_v, sizeof m.example_v,
                    "rate_hz %u, axis %zu: v_tick %lld, v_frac %d, a_tick %lld, a_frac %d; tick %u (%s): slot v.raw "
                    "%d, reference_axis v.raw %d; exact rate %.3Lf LSB from the slot",
                    c.cfg.rate_hz, a, static_cast<long long>(k.v_tick), k.v_frac, static_cast<long long>(k.a_tick),
                    k.a_frac, n, jump ? "closed form" : "recurrence", got.axis[a].v.raw, r.v.raw,
                    -error_lsb(got.axis[a].v.raw, ev));
    }
    m.cases_dv_over_1 += std::abs(dv) > 1 ? 1 : 0;
    m.dv = std::max(m.dv, std::abs(dv));
    m.da = std::max(m.da, std::abs(da));
  }
}

void report(const char* what, const Maxima& m) {
  std::printf("\n  %s: max |slot - (reference_axis - D)| = %lld LSB of Pos (at tick %u; %ld of %ld samples > 1 LSB), "
              "%d LSB of Q16 (v), %d (a); |slot - exact| <= %.4Lg LSB (excess over 1/2 + 2^-33 (n + n^2): %.3Lg), "
              "|reference_axis - exact| <= %.4Lg LSB; rate: |slot - exact| <= %.4Lg, |reference_axis - exact| <= %.4Lg "
              "LSB of Q16\n",
              what, static_cast<long long>(m.dp), m.n_dp, m.cases_dp_over_1, m.samples, m.dv, m.da, m.slot_exact,
              m.slot_excess, m.ref_exact, m.v_slot_exact, m.v_ref_exact);
  if (m.dp > 1) std::printf("  largest position difference: %s\n", m.example);
  if (m.dv > 1) std::printf("  largest rate difference (%ld samples > 1 LSB): %s\n", m.cases_dv_over_1, m.example_v);
}

/// The claim of slot.hpp (and of the task): position within 1 LSB of Pos, rate and
/// acceleration within 1 LSB of Q15.16 of reference_axis minus D.
void check_claim(const Maxima& m) {
  CHECK_TEXT(m.dp <= 1, "slot position more than 1 LSB of Pos from reference_axis - D (see the printed example)");
  CHECK_TEXT(m.dv <= 1, "slot rate more than 1 LSB of Q15.16 from reference_axis (see the printed example)");
  CHECK(m.da <= 1);
}

}  // namespace

// Against fc::reference_axis (the exact old closed form, reference.hpp) minus D, for
// random physical references of design::make_reference, ticks up to 10^5 (jumps and
// consecutive runs from random starts, and the last tick). The position is compared
// three ways: with reference_axis - D (<= 1 LSB of Pos: slot.hpp), and both with the
// exact value of the host's polynomial (slot: 1/2 LSB of rounding plus the documented
// 64-bit conversion 2^-65 (n + n^2) units; reference_axis: 1 LSB). Rates: <= 1 LSB of
// Q15.16. Maxima printed.
TEST(Slot, MatchesReferenceAxisMinusDUpTo1e5) {
  std::mt19937_64 rng(control_test::test_seed("Slot.MatchesReferenceAxisMinusDUpTo1e5"));
  Maxima m;
  const std::uint32_t n_max = 100000;
  for (int i = 0; i < 300; ++i) {
    const RefCase c = random_reference(rng, n_max);
    fc::SlotTrajectory s;
    CHECK(s.configure(c.cfg, c.D) == fc::ReferenceError::Ok);
    for (int k = 0; k < 200; ++k) compare(c, s, static_cast<std::uint32_t>(rng() % (n_max + 1)), true, m);
    std::uint32_t n = static_cast<std::uint32_t>(rng() % (n_max - 2000));
    for (int k = 0; k < 2000; ++k) compare(c, s, n++, false, m);
    compare(c, s, n_max, false, m);
  }
  report("ticks <= 1e5", m);
  check_claim(m);
}

// The same up to the end of the tick range (2^32 - 1), for references that stay in range
// that long (small speeds and accelerations).
TEST(Slot, MatchesReferenceAxisMinusDWholeTickRange) {
  std::mt19937_64 rng(control_test::test_seed("Slot.MatchesReferenceAxisMinusDWholeTickRange"));
  Maxima m;
  const std::uint32_t n_max = 0xFFFFFFFFu;
  for (int i = 0; i < 300; ++i) {
    const RefCase c = random_reference(rng, n_max);
    fc::SlotTrajectory s;
    CHECK(s.configure(c.cfg, c.D) == fc::ReferenceError::Ok);
    for (int k = 0; k < 100; ++k) compare(c, s, static_cast<std::uint32_t>(rng()), true, m);
    std::uint32_t n = n_max - 500;
    for (int k = 0; k < 500; ++k) compare(c, s, n++, false, m);
    compare(c, s, n_max, false, m);
  }
  report("ticks <= 2^32 - 1", m);
  check_claim(m);
}

// configure(): an invalid reference is refused with its error and the previous slot is
// kept (the next tick continues the recurrence of the old configuration); a new valid
// one takes effect at the next sample, also at the "next" tick (no stale recurrence).
TEST(Slot, ConfigureRefusesInvalidAndRestarts) {
  std::mt19937_64 rng(control_test::test_seed("Slot.ConfigureRefusesInvalidAndRestarts"));
  const fc::ReferenceConfig a = random_config(rng), b = random_config(rng);
  const std::array<fx::Dist, 2> Da = random_offset(rng), Db = random_offset(rng);
  fc::SlotTrajectory s, ra, rb;
  CHECK(s.configure(a, Da) == fc::ReferenceError::Ok);
  CHECK(ra.configure(a, Da) == fc::ReferenceError::Ok);
  CHECK(rb.configure(b, Db) == fc::ReferenceError::Ok);
  const std::uint32_t n = static_cast<std::uint32_t>(rng());
  CHECK(same(s.sample(n), ra.closed_form(n)));
  fc::ReferenceConfig bad = b;
  bad.rate_hz = 0;
  CHECK(s.configure(bad, Db) == fc::ReferenceError::RateOutOfRange);
  bad = b;
  bad.axis[1].a_frac = 121;
  CHECK(s.configure(bad, Db) == fc::ReferenceError::FracOutOfRange);
  bad = b;
  bad.axis[0].v_tick = std::int64_t{1} << 62;
  CHECK(s.configure(bad, Db) == fc::ReferenceError::MantissaTooLarge);
  CHECK(same(s.sample(n + 1), ra.closed_form(n + 1)));  // still a, recurrence intact
  CHECK(s.configure(b, Db) == fc::ReferenceError::Ok);
  CHECK(same(s.sample(n + 2), rb.closed_form(n + 2)));  // b at once
  CHECK(same(s.sample(n + 3), rb.closed_form(n + 3)));
}
