// Golden-vector image: recomputes every recorded set of one group (GOLDEN_GROUP_FIXED
// or GOLDEN_GROUP_CONTROL) with the cross-compiled core and requires bit-identical
// results; prints per op the vectors checked and the instructions per call (exact, from
// the SysTick counter), then the total. Also checks that a flipped bit is caught.
#include <cstddef>
#include <cstdint>

#include "golden/generated.hpp"
#include "golden/golden.hpp"
#include "golden/run.hpp"
#include "target.hpp"
#if defined(GOLDEN_GROUP_FIXED)
#include "golden/ops_fixed.hpp"
#endif
#if defined(GOLDEN_GROUP_CONTROL)
#include "golden/ops_control.hpp"
#endif
#if defined(GOLDEN_GROUP_NODE)
#include "golden/ops_node.hpp"
#endif
#if defined(GOLDEN_GROUP_AUTOPILOT)
#include "golden/ops_autopilot.hpp"
#endif

namespace {

struct TargetPlatform {
  [[gnu::always_inline]] static std::uint32_t begin() noexcept { return target::instr_begin(); }
  [[gnu::always_inline]] static std::uint32_t end(std::uint32_t t) noexcept { return target::instr_end(t); }
  static void write(const char* s) noexcept { target::write(s); }
  static void write_u(std::uint32_t v) noexcept { target::write_u(v); }
  static void write_hex(std::uint32_t v) noexcept { target::write_hex(v); }
  static void report_mismatch(const golden::Set& set, std::uint32_t k, const golden::Word* got) noexcept {
    const golden::Word* in = set.data + k * (std::size_t{set.n_in} + set.n_out);
    target::write("mismatch in ");
    target::write(set.name);
    target::write(" vector ");
    target::write_u(k);
    target::write(":");
    for (std::size_t i = 0; i < set.n_in; ++i) {
      target::write(" in ");
      target::write(in[i]);
    }
    for (std::size_t i = 0; i < set.n_out; ++i) {
      target::write(" want ");
      target::write(in[set.n_in + i]);
      target::write(" got ");
      target::write(got[i]);
    }
    target::write("\n");
  }
};

}  // namespace

int main() {
#if defined(GOLDEN_GROUP_FIXED)
  const golden::Group& group = golden::kFixedGroup;
  const golden::Set* sets = golden::generated::kFixedSets;
  const std::size_t n_sets = golden::generated::kFixedSetCount;
#elif defined(GOLDEN_GROUP_CONTROL)
  const golden::Group& group = golden::kControlGroup;
  const golden::Set* sets = golden::generated::kControlSets;
  const std::size_t n_sets = golden::generated::kControlSetCount;
#elif defined(GOLDEN_GROUP_NODE)
  const golden::Group& group = golden::kNodeGroup;
  const golden::Set* sets = golden::generated::kNodeSets;
  const std::size_t n_sets = golden::generated::kNodeSetCount;
#elif defined(GOLDEN_GROUP_AUTOPILOT)
  const golden::Group& group = golden::kAutopilotGroup;
  const golden::Set* sets = golden::generated::kAutopilotSets;
  const std::size_t n_sets = golden::generated::kAutopilotSetCount;
#else
#error "define GOLDEN_GROUP_FIXED, GOLDEN_GROUP_CONTROL, GOLDEN_GROUP_NODE or GOLDEN_GROUP_AUTOPILOT"
#endif
  std::uint32_t checked = 0;
  std::uint32_t failures = golden::run_group<TargetPlatform>(group, sets, n_sets, &checked);
  const bool caught = golden::corruption_detected<TargetPlatform>(group, sets, n_sets);
  target::write(caught ? "golden self-test: corruption detected\n" : "golden self-test: corruption NOT DETECTED\n");
  if (!caught) ++failures;
  target::write("golden ");
  target::write(group.name);
  target::write(": ");
  target::write_u(checked);
  target::write(" vectors checked on target, ");
  target::write_u(failures);
  target::write(" failures\n");
  return failures == 0 ? 0 : 1;
}
