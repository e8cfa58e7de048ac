// Instruction-count statistics of the target benchmarks (step_bench, autopilot_bench):
// count, min, max, sum and the rounded mean of 32-bit samples. Header-only, no heap.
#pragma once

#include <cstdint>

namespace bench {

struct Stats {
  std::uint32_t n = 0, min = 0xFFFFFFFFU, max = 0, sum = 0;
  void add(std::uint32_t v) noexcept {
    ++n;
    sum += v;
    if (v < min) min = v;
    if (v > max) max = v;
  }
  [[nodiscard]] std::uint32_t mean() const noexcept { return n == 0 ? 0U : (sum + n / 2U) / n; }
};

}  // namespace bench
