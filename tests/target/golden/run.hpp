// Runs a group of golden ops against recorded sets and prints one line per op; shared
// by the target images and the host check. Platform (see check_set in golden.hpp) also
// provides write(const char*), write_u(std::uint32_t), write_hex(std::uint32_t).
#pragma once

#include <cstddef>
#include <cstdint>

#include "golden/golden.hpp"

namespace golden {

/// Prints "golden <op>: <n> vectors bit-identical, instr min/mean/max" per op and
/// returns the number of failures: mismatching vectors, ops without a recorded set,
/// sets without an op, and sets of the wrong shape.
template <class Platform>
std::uint32_t run_group(const Group& g, const Set* sets, std::size_t n_sets, std::uint32_t* total_checked) noexcept {
  std::uint32_t failures = 0;
  std::uint32_t checked = 0;
  auto one = [&](const char* name, auto const& op) {
    const Set* set = nullptr;
    for (std::size_t s = 0; s < n_sets; ++s) {
      if (same_name(sets[s].name, name)) set = &sets[s];
    }
    Platform::write("golden ");
    Platform::write(g.name);
    Platform::write(" ");
    Platform::write(name);
    if (set == nullptr) {
      Platform::write(": NO RECORDED VECTORS\n");
      ++failures;
      return;
    }
    const SetResult r = check_set<Platform>(op, *set);
    checked += r.checked;
    failures += r.mismatches;
    Platform::write(": ");
    Platform::write_u(r.checked);
    if (r.mismatches != 0) {
      Platform::write(" vectors, MISMATCHES ");
      Platform::write_u(r.mismatches);
      Platform::write(" (first at ");
      Platform::write_u(r.first_bad);
      Platform::write(")\n");
      return;
    }
    Platform::write(" vectors bit-identical");
    if (r.checked != 0 && r.instr_max != 0) {
      Platform::write("; instr min ");
      Platform::write_u(r.instr_min);
      Platform::write(" mean ");
      // mean without 64-bit division: the sum of < 2^16 calls of < 2^16 fits 32 bits.
      const auto sum = static_cast<std::uint32_t>(r.instr_sum > 0xFFFFFFFFU ? 0xFFFFFFFFU : r.instr_sum);
      Platform::write_u(sum / r.checked);
      Platform::write(" max ");
      Platform::write_u(r.instr_max);
    }
    Platform::write("\n");
  };
  for (std::size_t i = 0; i < g.n_pure; ++i) one(g.pure[i].name, g.pure[i]);
  for (std::size_t i = 0; i < g.n_seq; ++i) one(g.seq[i].name, g.seq[i]);
  // Every recorded set must belong to an op of this build.
  for (std::size_t s = 0; s < n_sets; ++s) {
    bool known = false;
    for (std::size_t i = 0; i < g.n_pure; ++i) known = known || same_name(sets[s].name, g.pure[i].name);
    for (std::size_t i = 0; i < g.n_seq; ++i) known = known || same_name(sets[s].name, g.seq[i].name);
    if (!known) {
      Platform::write("golden: recorded set without an op: ");
      Platform::write(sets[s].name);
      Platform::write("\n");
      ++failures;
    }
  }
  if (total_checked != nullptr) *total_checked += checked;
  return failures;
}

/// The checker's own negative test: a copy of the first vector of the group's first op
/// (pure, else sequence: replayed from reset) with one output bit flipped must be
/// reported as a mismatch. Returns true if it was.
template <class Platform>
bool corruption_detected(const Group& g, const Set* sets, std::size_t n_sets) noexcept {
  const char* name = g.n_pure != 0 ? g.pure[0].name : (g.n_seq != 0 ? g.seq[0].name : nullptr);
  if (name == nullptr) return false;
  const Set* set = nullptr;
  for (std::size_t s = 0; s < n_sets; ++s) {
    if (same_name(sets[s].name, name)) set = &sets[s];
  }
  if (set == nullptr || set->count == 0) return false;
  Word copy[2 * kMaxWords] = {};
  const std::size_t stride = std::size_t{set->n_in} + set->n_out;
  for (std::size_t i = 0; i < stride; ++i) copy[i] = set->data[i];
  copy[set->n_in] ^= 1;  // flip the lowest bit of the first output word
  const Set bad{set->name, set->n_in, set->n_out, 1, copy};
  Platform::write("golden self-test (one output bit flipped on purpose): ");
  const SetResult r = g.n_pure != 0 ? check_set<Platform>(g.pure[0], bad) : check_set<Platform>(g.seq[0], bad);
  return r.mismatches == 1;
}

}  // namespace golden
