// Host recomputation of the golden sets: the checker code the target images run,
// compiled for the host and run over the host-generated data. All ops must match (the
// same code on the same machine), and a flipped bit must be caught, which shows the
// comparison can fail.
#include <cinttypes>
#include <cstdint>
#include <cstdio>
#include <set>
#include <vector>

#include "golden/generated.hpp"
#include "golden/golden.hpp"
#include "golden/ops_fixed.hpp"
#include "golden/run.hpp"
#if defined(GOLDEN_HAS_CONTROL)
#include "golden/ops_control.hpp"
#include "golden/ops_node.hpp"
#endif
#if defined(GOLDEN_HAS_AUTOPILOT)
#include "golden/ops_autopilot.hpp"
#endif

namespace {

struct HostPlatform {
  static std::uint32_t begin() noexcept { return 0; }
  static std::uint32_t end(std::uint32_t) noexcept { return 0; }
  static void write(const char* s) noexcept { std::fputs(s, stdout); }
  static void write_u(std::uint32_t v) noexcept { std::printf("%" PRIu32, v); }
  static void write_hex(std::uint32_t v) noexcept { std::printf("0x%08" PRIx32, v); }
  static void report_mismatch(const golden::Set& set, std::uint32_t k, const golden::Word* got) noexcept {
    const golden::Word* in = set.data + k * (std::size_t{set.n_in} + set.n_out);
    std::printf("mismatch in %s vector %" PRIu32 ":", set.name, k);
    for (std::size_t i = 0; i < set.n_in; ++i) std::printf(" in %" PRId32, in[i]);
    for (std::size_t i = 0; i < set.n_out; ++i) std::printf(" want %" PRId32 " got %" PRId32, in[set.n_in + i], got[i]);
    std::printf("\n");
  }
};

/// A set whose outputs are all the same (every input saturating, say) checks little:
/// require at least a quarter of the vectors to have distinct outputs.
std::uint32_t degenerate_sets(const golden::Set* sets, std::size_t n) {
  std::uint32_t bad = 0;
  for (std::size_t s = 0; s < n; ++s) {
    const golden::Set& set = sets[s];
    std::set<std::vector<golden::Word>> distinct;
    for (std::uint32_t k = 0; k < set.count; ++k) {
      const golden::Word* out = set.data + k * (std::size_t{set.n_in} + set.n_out) + set.n_in;
      distinct.insert(std::vector<golden::Word>(out, out + set.n_out));
    }
    if (distinct.size() * 4 < set.count) {
      std::printf("golden set %s: only %zu distinct outputs in %" PRIu32 " vectors\n", set.name, distinct.size(),
                  set.count);
      ++bad;
    }
  }
  return bad;
}

}  // namespace

int main() {
  using golden::generated::kFixedSetCount;
  using golden::generated::kFixedSets;
  std::uint32_t checked = 0;
  std::uint32_t failures = golden::run_group<HostPlatform>(golden::kFixedGroup, kFixedSets, kFixedSetCount, &checked);
#if defined(GOLDEN_HAS_CONTROL)
  failures += golden::run_group<HostPlatform>(golden::kControlGroup, golden::generated::kControlSets,
                                              golden::generated::kControlSetCount, &checked);
  failures += golden::run_group<HostPlatform>(golden::kNodeGroup, golden::generated::kNodeSets,
                                              golden::generated::kNodeSetCount, &checked);
#endif
#if defined(GOLDEN_HAS_AUTOPILOT)
  failures += golden::run_group<HostPlatform>(golden::kAutopilotGroup, golden::generated::kAutopilotSets,
                                              golden::generated::kAutopilotSetCount, &checked);
  failures += degenerate_sets(golden::generated::kAutopilotSets, golden::generated::kAutopilotSetCount);
#endif
  failures += degenerate_sets(kFixedSets, kFixedSetCount);
#if defined(GOLDEN_HAS_CONTROL)
  failures += degenerate_sets(golden::generated::kControlSets, golden::generated::kControlSetCount);
  failures += degenerate_sets(golden::generated::kNodeSets, golden::generated::kNodeSetCount);
#endif
  const bool caught = golden::corruption_detected<HostPlatform>(golden::kFixedGroup, kFixedSets, kFixedSetCount);
  std::printf("golden self-test: corruption %s\n", caught ? "detected" : "NOT DETECTED");
  if (!caught) ++failures;
  std::printf("golden host check: %" PRIu32 " vectors checked, %" PRIu32 " failures\n", checked, failures);
  return failures == 0 ? 0 : 1;
}
