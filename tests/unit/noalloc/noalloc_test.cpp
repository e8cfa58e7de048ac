// No-allocation proof for the firmware core on the host.
//
// This binary replaces the global operator new/new[]/delete/delete[] (all forms) and
// wraps malloc, calloc, realloc, free, aligned_alloc and posix_memalign at link time
// (-Wl,--wrap=..., which redirects every reference from the statically linked objects:
// the core archive and this test). While a measured region is armed, any call is
// recorded and fails the test. Inside the region the test drives the core's public API
// through the golden op tables (tests/target/golden/ops_*.hpp: every fixed-point
// function, and every control law and the vehicle controller once their table exists),
// so a function added to a table is covered here too.
// Negative tests: a probe archive that allocates (noalloc_probe.cpp) must be caught.
// Own main, not CppUTest: CppUTest's leak detector replaces new/malloc itself.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <new>
#include <random>
#include <string_view>
#include <vector>

#include "golden/golden.hpp"
#include "golden/ops_fixed.hpp"
#include "golden_inputs.hpp"
#if __has_include("golden/ops_control.hpp")
#include "golden/ops_control.hpp"
#define NOALLOC_HAS_CONTROL 1
#endif
#if __has_include("golden/ops_node.hpp")
#include "golden/ops_node.hpp"
#define NOALLOC_HAS_NODE_OP 1
#endif
#if __has_include("golden/ops_autopilot.hpp")
#include "golden/ops_autopilot.hpp"
#define NOALLOC_HAS_AUTOPILOT 1
#endif
#include "noalloc_probe.hpp"
#if defined(NOALLOC_WITH_NODE)
#include "node/node_harness.hpp"
#endif

// ------------------------------------------------------------------ the trap

namespace {
bool g_armed = false;
std::size_t g_events = 0;
const char* g_first = nullptr;

void note(const char* what) noexcept {
  if (!g_armed) return;
  if (g_events == 0) g_first = what;
  ++g_events;
}

struct Region {
  Region() noexcept {
    g_events = 0;
    g_first = nullptr;
    g_armed = true;
  }
  ~Region() { g_armed = false; }
  Region(const Region&) = delete;
  Region& operator=(const Region&) = delete;
};
}  // namespace

extern "C" {
void* __real_malloc(std::size_t);
void* __real_calloc(std::size_t, std::size_t);
void* __real_realloc(void*, std::size_t);
void __real_free(void*);
void* __real_aligned_alloc(std::size_t, std::size_t);
int __real_posix_memalign(void**, std::size_t, std::size_t);

void* __wrap_malloc(std::size_t n) { note("malloc"); return __real_malloc(n); }
void* __wrap_calloc(std::size_t n, std::size_t s) { note("calloc"); return __real_calloc(n, s); }
void* __wrap_realloc(void* p, std::size_t n) { note("realloc"); return __real_realloc(p, n); }
void __wrap_free(void* p) { if (p != nullptr) note("free"); __real_free(p); }
void* __wrap_aligned_alloc(std::size_t a, std::size_t n) { note("aligned_alloc"); return __real_aligned_alloc(a, n); }
int __wrap_posix_memalign(void** p, std::size_t a, std::size_t n) { note("posix_memalign"); return __real_posix_memalign(p, a, n); }
}

namespace {
void* checked_new(std::size_t n, const char* what) {
  note(what);
  void* p = __real_malloc(n == 0 ? 1 : n);
  if (p == nullptr) std::abort();
  return p;
}
void* checked_new_aligned(std::size_t n, std::align_val_t al, const char* what) {
  note(what);
  void* p = nullptr;
  if (__real_posix_memalign(&p, static_cast<std::size_t>(al) < sizeof(void*) ? sizeof(void*) : static_cast<std::size_t>(al),
                            n == 0 ? 1 : n) != 0) std::abort();
  return p;
}
void checked_delete(void* p, const char* what) noexcept {
  if (p != nullptr) note(what);
  __real_free(p);
}
}  // namespace

void* operator new(std::size_t n) { return checked_new(n, "operator new"); }
void* operator new[](std::size_t n) { return checked_new(n, "operator new[]"); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept { return checked_new(n, "operator new(nothrow)"); }
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept { return checked_new(n, "operator new[](nothrow)"); }
void* operator new(std::size_t n, std::align_val_t a) { return checked_new_aligned(n, a, "operator new(align)"); }
void* operator new[](std::size_t n, std::align_val_t a) { return checked_new_aligned(n, a, "operator new[](align)"); }
void operator delete(void* p) noexcept { checked_delete(p, "operator delete"); }
void operator delete[](void* p) noexcept { checked_delete(p, "operator delete[]"); }
void operator delete(void* p, std::size_t) noexcept { checked_delete(p, "operator delete(sized)"); }
void operator delete[](void* p, std::size_t) noexcept { checked_delete(p, "operator delete[](sized)"); }
void operator delete(void* p, std::align_val_t) noexcept { checked_delete(p, "operator delete(align)"); }
void operator delete[](void* p, std::align_val_t) noexcept { checked_delete(p, "operator delete[](align)"); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { checked_delete(p, "operator delete(sized,align)"); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { checked_delete(p, "operator delete[](sized,align)"); }

// ------------------------------------------------------------------ the tests

namespace {

constexpr std::uint64_t kSeed = 20261213;
constexpr std::uint32_t kVectors = 300;

int g_passed = 0;
int g_failed = 0;

void verdict(const char* name, bool ok, const char* detail) {
  std::printf("%s %s%s%s\n", ok ? "PASS" : "FAIL", name, detail[0] != '\0' ? ": " : "", detail);
  (ok ? g_passed : g_failed)++;
}

/// Runs every pure op of a group over kVectors drawn inputs; only the calls are armed.
void pure_ops_allocate_nothing(const golden::Group& g) {
  std::mt19937_64 rng(kSeed);
  for (std::size_t i = 0; i < g.n_pure; ++i) {
    const golden::PureOp& op = g.pure[i];
    std::vector<golden::Word> in(std::size_t{kVectors} * golden::kMaxWords);
    for (std::uint32_t k = 0; k < kVectors; ++k) {
      for (std::size_t w = 0; w < op.n_in; ++w) in[k * golden::kMaxWords + w] = golden::gen::draw(op.dom[w], k, w, rng);
    }
    std::size_t events = 0;
    const char* first = nullptr;
    {
      const Region r;
      golden::Word out[golden::kMaxWords];
      for (std::uint32_t k = 0; k < kVectors; ++k) op.fn(&in[k * golden::kMaxWords], out);
      events = g_events;
      first = g_first;
    }
    char name[160];
    std::snprintf(name, sizeof name, "%s/%s allocates nothing", g.name, op.name);
    char detail[96] = "";
    if (events != 0) std::snprintf(detail, sizeof detail, "%zu allocation calls, first %s", events, first);
    verdict(name, events == 0, detail);
  }
}

/// Resets and steps every sequence op (control laws) with drawn inputs, all armed.
void seq_ops_allocate_nothing(const golden::Group& g) {
  std::mt19937_64 rng(kSeed + 1);
  for (std::size_t i = 0; i < g.n_seq; ++i) {
    const golden::SeqOp& op = g.seq[i];
    std::vector<golden::Word> in(std::size_t{kVectors} * golden::kMaxWords);
    for (std::uint32_t k = 0; k < kVectors; ++k) {
      for (std::size_t w = 0; w < op.n_in; ++w) in[k * golden::kMaxWords + w] = golden::gen::draw(op.dom[w], k, w, rng);
    }
    std::size_t events = 0;
    const char* first = nullptr;
    {
      const Region r;
      op.reset();
      golden::Word out[golden::kMaxWords];
      for (std::uint32_t k = 0; k < kVectors; ++k) op.step(&in[k * golden::kMaxWords], out);
      events = g_events;
      first = g_first;
    }
    char name[160];
    std::snprintf(name, sizeof name, "%s/%s (construct, reset, %u steps) allocates nothing", g.name, op.name,
                  kVectors);
    char detail[96] = "";
    if (events != 0) std::snprintf(detail, sizeof detail, "%zu allocation calls, first %s", events, first);
    verdict(name, events == 0, detail);
  }
}

#if defined(NOALLOC_WITH_NODE)
/// The whole vehicle application: three VehicleNodes (V1 -> V2 -> V3, the node tests'
/// chain scenario) on the fake CAN bus, 300 control periods. Building the scenario and
/// the nodes' configuration (host code: TOML, strings) is outside the region; each
/// period's node steps and the bus delivery are inside it, the plant integration
/// (host double-precision model) between regions.
void node_periods_allocate_nothing() {
  const scenario::Scenario s = nodetest::chain_scenario();
  nodetest::Formation<3> f(s);
  const double dt = s.sim.period();
  std::size_t events = 0;
  const char* first = nullptr;
  std::uint32_t sent = 0;
  std::uint32_t ran = 0;
  for (std::uint32_t k = 0; k < 300; ++k) {
    {
      const Region r;
      for (std::size_t i = 0; i < 3; ++i) {
        f.sensor(i).tick = k;
        const auto& rep = f.node(i).step(hal::Tick{k, 0, 0});
        sent += rep.published ? 1U : 0U;
        ran += rep.law_ran ? 1U : 0U;
      }
      f.bus().step();
      if (g_events != 0 && events == 0) first = g_first;
      events += g_events;
    }
    for (std::size_t i = 0; i < 3; ++i) {
      const sim::UnicycleInput u{fx::host::to_double(f.actuator(i).last.v_dot), fx::host::to_double(f.actuator(i).last.omega)};
      f.plant(i) = sim::unicycle_step(f.plant(i), u, dt, s.sim.world_substeps);
    }
  }
  char detail[128] = "";
  if (events != 0) std::snprintf(detail, sizeof detail, "%zu allocation calls, first %s", events, first);
  verdict("node/3 VehicleNodes on the fake bus, 300 periods, allocate nothing", events == 0, detail);
  char work[96];
  std::snprintf(work, sizeof work, "law ran in %u node periods, %u STATE_DEV frames sent", ran, sent);
  verdict("node/the periods did work (law ran, states published)", ran > 600 && sent > 600, work);
}
#endif

/// Negative tests: an archive that allocates, linked like the core, must be caught.
void trap_catches(const char* name, void (*alloc)(), const char* expect_first) {
  std::size_t events = 0;
  const char* first = nullptr;
  {
    const Region r;
    alloc();
    events = g_events;
    first = g_first;
  }
  char detail[96];
  std::snprintf(detail, sizeof detail, "%zu calls recorded, first %s", events, first != nullptr ? first : "(none)");
  const bool ok = events > 0 && first != nullptr && std::string_view(first) == expect_first;
  verdict(name, ok, detail);
}

}  // namespace

int main() {
  std::printf("noalloc: seed %llu, %u vectors per op\n", static_cast<unsigned long long>(kSeed), kVectors);
  pure_ops_allocate_nothing(golden::kFixedGroup);
#if defined(NOALLOC_HAS_CONTROL)
  pure_ops_allocate_nothing(golden::kControlGroup);
  seq_ops_allocate_nothing(golden::kControlGroup);
#else
  static_cast<void>(&seq_ops_allocate_nothing);
#endif
#if defined(NOALLOC_HAS_NODE_OP)
  seq_ops_allocate_nothing(golden::kNodeGroup);
#endif
#if defined(NOALLOC_HAS_AUTOPILOT)
  seq_ops_allocate_nothing(golden::kAutopilotGroup);
#endif
#if defined(NOALLOC_WITH_NODE)
  node_periods_allocate_nothing();
#endif
  trap_catches("trap catches malloc from an archive", &noalloc_probe::call_malloc, "malloc");
  trap_catches("trap catches calloc from an archive", &noalloc_probe::call_calloc, "calloc");
  trap_catches("trap catches operator new from an archive", &noalloc_probe::call_new, "operator new");
  trap_catches("trap catches operator new[] from an archive", &noalloc_probe::call_new_array, "operator new[]");
  std::printf("noalloc: %d passed, %d failed\n", g_passed, g_failed);
  return g_failed == 0 ? 0 : 1;
}
