// Seed for the protocol property tests: FORMATION_SEED from the environment, else a
// fixed default; printed once so any failure can be replayed.
#pragma once

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <random>

namespace prototest {

inline std::uint64_t seed() {
  static const std::uint64_t s = [] {
    const char* e = std::getenv("FORMATION_SEED");
    const std::uint64_t v = e != nullptr ? std::strtoull(e, nullptr, 0) : 0x5EED2026u;
    std::printf("\n[protocol tests] FORMATION_SEED=%llu\n", static_cast<unsigned long long>(v));
    return v;
  }();
  return s;
}

/// A generator for one test: the global seed mixed with the test's own salt.
inline std::mt19937_64 rng(std::uint64_t salt) { return std::mt19937_64(seed() ^ (salt * 0x9E3779B97F4A7C15ull)); }

}  // namespace prototest
