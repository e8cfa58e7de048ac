// Instruction-count statistics of the target benchmarks (step_bench, autopilot_bench):
// count, min, max, sum and the rounded mean of 32-bit samples, and the pieces of their
// printed lines that both write. Header-only, no heap.
#pragma once

#include <cstdint>

#include "target.hpp"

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

/// a / b with two decimals ("1.23").
inline void write_ratio(std::uint32_t a, std::uint32_t b) {
  const std::uint32_t r = b == 0 ? 0U : (a * 100U + b / 2U) / b;
  target::write_u(r / 100U);
  target::write(".");
  if (r % 100U < 10U) target::write("0");
  target::write_u(r % 100U);
}

/// " instr fixed min/max a/b, float min/max c/d" of a "range" line.
inline void write_ranges(const Stats& fixed, const Stats& flt) {
  target::write(" instr fixed min/max ");
  target::write_u(fixed.min);
  target::write("/");
  target::write_u(fixed.max);
  target::write(", float min/max ");
  target::write_u(flt.min);
  target::write("/");
  target::write_u(flt.max);
}

}  // namespace bench
