// Seeds for the randomised control tests: FORMATION_SEED overrides, else a fresh one;
// always printed so that a failure can be replayed.
#pragma once

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <random>

namespace control_test {

inline std::uint64_t test_seed(const char* what) {
  std::uint64_t s = 0;
  if (const char* env = std::getenv("FORMATION_SEED"); env != nullptr && *env != '\0') {
    s = std::strtoull(env, nullptr, 0);
  } else {
    s = (static_cast<std::uint64_t>(std::random_device{}()) << 32) ^ std::random_device{}();
  }
  std::printf("\n[%s] FORMATION_SEED=%llu\n", what, static_cast<unsigned long long>(s));
  return s;
}

}  // namespace control_test
