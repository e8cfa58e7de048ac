// The autopilot part of the step benchmark (step_bench.cpp calls it): instructions per
// fa::Autopilot::step against the same law written plainly in single-precision float
// (autopilot_bench.cpp), on the recorded inputs of the golden set "Autopilot aircraft
// loop" (the nonlinear Aerosonde, 200 periods). docs/performance.md, "Autopilot step".
#pragma once

namespace apbench {
/// Prints "autopilot step fixed: N instr, float: M instr, ratio R" and a range line;
/// checks the float outputs against the fixed ones (loosely) and the fixed ones against
/// the recorded vectors (bit for bit).
void run() noexcept;
}  // namespace apbench
