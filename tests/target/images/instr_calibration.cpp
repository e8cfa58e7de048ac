// Calibrates and verifies the SysTick instruction counter (target.hpp) on the
// emulated machine: regions of known instruction count, hand-counted in startup.S,
// must be measured exactly; the ticks per instruction must equal the build's ratio
// (clock * 2^shift / 1e9); and the same region must give the same count every time.
// The ctest runs this image twice and compares every "instr" line (repeatability
// across runs).
#include <cstdint>

#include "target.hpp"

namespace {

// A region counted from C++: a fixed, branch-free body the compiler cannot remove.
[[gnu::noinline]] std::uint32_t measured_call(std::uint32_t x) {
  __asm__ volatile("" : "+r"(x));
  return x * 3U + 1U;
}

}  // namespace

int main() {
  const target::TickRatio r = target::instr_ratio();
  target::write("instr ratio: ");
  target::write_u(r.num);
  target::write(" ticks per ");
  target::write_u(r.den);
  target::write(" instructions\n");

  // Straight-line NOPs: a 67-instruction region.
  const std::uint32_t nop_ticks = target::ticks_raw_nops();
  const std::uint32_t nop_instr = target::ticks_to_instructions(nop_ticks);
  target::write("instr nops: ticks ");
  target::write_u(nop_ticks);
  target::write(" -> ");
  target::write_u(nop_instr);
  target::write(" instructions (expected ");
  target::write_u(target::kNopsRegionInstructions);
  target::write(")\n");
  TARGET_CHECK(nop_instr == target::kNopsRegionInstructions);

  // Loops of known length, up to about 2.1 million instructions.
  static constexpr std::uint32_t kIterations[] = {1U, 2U, 3U, 5U, 10U, 100U, 1000U, 12345U, 1000000U};
  for (const std::uint32_t n : kIterations) {
    const std::uint32_t ticks = target::ticks_raw_loop(n);
    const std::uint32_t got = target::ticks_to_instructions(ticks);
    const std::uint32_t want = target::loop_region_instructions(n);
    target::write("instr loop ");
    target::write_u(n);
    target::write(": ticks ");
    target::write_u(ticks);
    target::write(" -> ");
    target::write_u(got);
    target::write(" instructions (expected ");
    target::write_u(want);
    target::write(")\n");
    TARGET_CHECK(got == want);
    // The tick count itself is within one tick of want * ratio.
    const std::uint32_t ideal_x_den = (want + target::kReadOverhead) * r.num;
    const std::uint32_t ticks_x_den = ticks * r.den;
    const std::uint32_t err = ideal_x_den > ticks_x_den ? ideal_x_den - ticks_x_den : ticks_x_den - ideal_x_den;
    TARGET_CHECK(err < r.den);
  }

  // Repeatability inside one run: the same call measured several times.
  std::uint32_t first = 0;
  for (std::uint32_t k = 0; k < 5U; ++k) {
    const std::uint32_t t = target::instr_begin();
    const std::uint32_t y = measured_call(k);
    const std::uint32_t n = target::instr_end(t);
    TARGET_CHECK(y == k * 3U + 1U);
    if (k == 0) first = n;
    TARGET_CHECK(n == first);
  }
  target::write("instr measured_call: ");
  target::write_u(first);
  target::write(" instructions\n");

  // An empty region: only the caller's glue and the `bl instr_end`.
  const std::uint32_t t0 = target::instr_begin();
  const std::uint32_t empty = target::instr_end(t0);
  target::write("instr empty region: ");
  target::write_u(empty);
  target::write(" instructions\n");
  TARGET_CHECK(empty == 1U);  // the `bl formation_instr_end`

  return target::failures() == 0 ? 0 : 1;
}
