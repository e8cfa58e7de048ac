// Shared helpers of the fixed-point tests: a seeded generator (FORMATION_SEED or a
// fresh random seed, always printed), log-uniform samplers, exact 128-bit integers and a
// max-error tracker that remembers its worst input.
#pragma once

#include <cinttypes>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <random>

namespace fxtest {

__extension__ using i128 = __int128;
__extension__ using u128 = unsigned __int128;

/// Samples per random test (the brief asks for >= 1e5).
inline constexpr int kSamples = 200000;

/// The process-wide seed: FORMATION_SEED if set, else from std::random_device.
inline std::uint64_t base_seed() {
  static const std::uint64_t seed = [] {
    std::uint64_t s = 0;
    if (const char* env = std::getenv("FORMATION_SEED"); env != nullptr && *env != '\0') {
      s = std::strtoull(env, nullptr, 0);
    } else {
      std::random_device rd;
      s = (static_cast<std::uint64_t>(rd()) << 32) ^ rd();
    }
    std::printf("\n[fixed tests] seed = %" PRIu64 " (rerun with FORMATION_SEED=%" PRIu64 ")\n", s, s);
    return s;
  }();
  return seed;
}

/// A generator for one test: the base seed mixed with the test's own tag, so tests are
/// reproducible individually and do not share a stream.
inline std::mt19937_64 rng_for(const char* tag) {
  std::uint64_t h = 1469598103934665603ull;  // FNV-1a of the tag
  for (const char* p = tag; *p != '\0'; ++p) h = (h ^ static_cast<unsigned char>(*p)) * 1099511628211ull;
  return std::mt19937_64(base_seed() ^ h);
}

/// Uniform in [lo, hi] (inclusive), 64-bit.
inline std::uint64_t uniform_u64(std::mt19937_64& g, std::uint64_t lo, std::uint64_t hi) {
  return std::uniform_int_distribution<std::uint64_t>(lo, hi)(g);
}

/// Log-uniform unsigned value with a bit length uniform in [min_bits, max_bits]
/// (1 <= min_bits <= max_bits <= 64): every binade is sampled equally often.
inline std::uint64_t log_uniform_bits(std::mt19937_64& g, int min_bits, int max_bits) {
  const int b = std::uniform_int_distribution<int>(min_bits, max_bits)(g);
  const std::uint64_t top = std::uint64_t{1} << (b - 1);
  const std::uint64_t span = top - 1;  // low bits below the leading one
  return top | (span == 0 ? 0 : (g() & span));
}

/// Log-uniform signed int32 raw value: magnitude 1 .. 2^31 (INT32_MIN included), random sign.
inline std::int32_t log_uniform_raw32(std::mt19937_64& g) {
  const std::uint64_t m = log_uniform_bits(g, 1, 32);  // [1, 2^32)
  const std::int64_t mag = static_cast<std::int64_t>(m > (std::uint64_t{1} << 31) ? (m >> 1) : m);
  const std::int64_t v = (g() & 1u) != 0 ? -mag : mag;
  return static_cast<std::int32_t>(v < INT32_MIN ? INT32_MIN : (v > INT32_MAX ? INT32_MAX : v));
}

/// Uniform full-range raw values (every bit pattern), for the saturation properties.
inline std::int32_t any_raw32(std::mt19937_64& g) { return static_cast<std::int32_t>(static_cast<std::uint32_t>(g())); }
inline std::int64_t any_raw64(std::mt19937_64& g) { return static_cast<std::int64_t>(g()); }

/// Log-uniform double in [lo, hi], lo > 0.
inline double log_uniform(std::mt19937_64& g, double lo, double hi) {
  return std::exp(std::uniform_real_distribution<double>(std::log(lo), std::log(hi))(g));
}

/// Clamp an exact 128-bit value into int32 / int64.
inline std::int32_t clamp32(i128 v) {
  return static_cast<std::int32_t>(v > INT32_MAX ? INT32_MAX : (v < INT32_MIN ? INT32_MIN : v));
}
inline std::int64_t clamp64(i128 v) {
  return static_cast<std::int64_t>(v > INT64_MAX ? INT64_MAX : (v < INT64_MIN ? INT64_MIN : v));
}

/// floor(v / 2^s + 1/2) for s > 0, v * 2^s for s <= 0, exactly (|v| * 2^|s| < 2^126).
inline i128 round_shift(i128 v, int s) {
  if (s <= 0) return v * (static_cast<i128>(1) << -s);
  const i128 d = static_cast<i128>(1) << s;
  i128 q = v / d;  // truncates towards zero
  if (q * d > v) --q;  // floor
  const i128 rem = v - q * d;
  return 2 * rem >= d ? q + 1 : q;
}

/// Tracks the largest error seen and the (up to two) inputs that produced it.
struct MaxErr {
  const char* name;
  const char* unit;
  double max = 0.0;
  long long in1 = 0;
  long long in2 = 0;
  long samples = 0;

  void add(double err, long long a = 0, long long b = 0) {
    ++samples;
    if (err > max) {
      max = err;
      in1 = a;
      in2 = b;
    }
  }
  void print(double bound) const {
    std::printf("\n[fixed tests] %-30s max error %.6g %s (bound %.6g; %ld samples; worst at %lld, %lld)\n", name,
                max, unit, bound, samples, in1, in2);
  }
};

}  // namespace fxtest
