// Host-only input generation for the golden vectors: edge values and seeded random
// words per golden::Dom, and recording of stateful (sequence) ops.
#pragma once

#include <array>
#include <cstdint>
#include <random>
#include <vector>

#include "golden/golden.hpp"

namespace golden::gen {

inline std::vector<Word> edges(Dom d) {
  switch (d) {
    case Dom::kAny:
    case Dom::kMag:
      return {0, 1, -1, 2, -2, INT32_MAX, INT32_MIN, INT32_MAX - 1, INT32_MIN + 1, 1 << 16, -(1 << 16),
              1 << 30, -(1 << 30), 0x8000, -0x8000, 46341 << 15};
    case Dom::kPos:
      return {0, 1, 2, 3, INT32_MAX, INT32_MAX - 1, 1 << 16, 1 << 30, (1 << 30) - 1, 0x8000};
    case Dom::kSmall:
      return {0, 1, -1, 4095, -4096, 2, -2, INT32_MAX, INT32_MIN};
    case Dom::kHi32:
      return {0, -1, 1, -2};
    case Dom::kShift:
      return {0, 1, -1, 2, -2, 15, 16, 30, 31, 32, 33, -31, -32, -33, 40, -40};
    case Dom::kBool:
      return {0, 1};
  }
  return {0};
}

/// Word `w` of vector `k`: the first 16 vectors walk the domain's edge values (the
/// words offset against each other so edge pairs mix), later ones take an edge value
/// with probability 1/8 and a random draw otherwise.
inline Word draw(Dom d, std::uint32_t k, std::size_t w, std::mt19937_64& rng) {
  const std::vector<Word> e = edges(d);
  if (k < 16) return e[(k + 5 * w) % e.size()];
  if (rng() % 8 == 0) return e[rng() % e.size()];
  const auto bits = static_cast<std::uint32_t>(rng());
  auto log_uniform = [&](unsigned max_bits) {
    const unsigned nb = static_cast<unsigned>(rng() % (max_bits + 1));  // 0..max_bits significant bits
    const std::uint32_t mask = nb >= 32 ? 0xFFFFFFFFU : ((1U << nb) - 1U);
    return bits & mask;
  };
  switch (d) {
    case Dom::kAny:
      return static_cast<Word>(bits);
    case Dom::kMag: {
      const auto m = static_cast<Word>(log_uniform(31));
      return (rng() & 1U) != 0 ? -m : m;
    }
    case Dom::kPos:
      return static_cast<Word>(log_uniform(31));
    case Dom::kSmall: {
      const auto m = static_cast<Word>(log_uniform(12));
      return (rng() & 1U) != 0 ? -m : m;
    }
    case Dom::kHi32:
      return (rng() % 4 != 0) ? -static_cast<Word>(rng() & 1U) : static_cast<Word>(rng() % 9) - 4;
    case Dom::kShift:
      return static_cast<Word>(rng() % 81) - 40;
    case Dom::kBool:
      return static_cast<Word>(rng() & 1U);
  }
  return 0;
}

/// Drives a sequence op: given the step index and the previous outputs, fills the next
/// inputs (a closed loop through a plant model, or a scripted run). Returns false to
/// stop early.
using Driver = bool (*)(std::uint32_t k, const Word* prev_out, Word* in, std::mt19937_64& rng);

/// The default driver: independent random inputs from the op's domains.
inline std::vector<Word> record_sequence(const SeqOp& op, std::uint32_t count, std::mt19937_64& rng,
                                         Driver driver = nullptr) {
  std::vector<Word> words;
  op.reset();
  std::array<Word, kMaxWords> out{};
  for (std::uint32_t k = 0; k < count; ++k) {
    std::array<Word, kMaxWords> in{};
    if (driver != nullptr) {
      if (!driver(k, out.data(), in.data(), rng)) break;
    } else {
      for (std::size_t w = 0; w < op.n_in; ++w) in[w] = draw(op.dom[w], k, w, rng);
    }
    op.step(in.data(), out.data());
    words.insert(words.end(), in.begin(), in.begin() + op.n_in);
    words.insert(words.end(), out.begin(), out.begin() + op.n_out);
  }
  return words;
}

}  // namespace golden::gen
