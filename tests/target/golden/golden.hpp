// Golden vectors: firmware functions evaluated on the host and re-evaluated on the
// target, which must reproduce every output bit for bit. See docs/target.md,
// "Golden vectors".
//
// An op adapts one firmware function to raw 32-bit words: Adapt<fn> decodes the
// arguments from words (Codec<T> per type), calls fn, encodes the result. The same op
// tables (ops_*.hpp) are compiled into the host generator (tests/target/gen), the
// target images (tests/target/images/golden_main.cpp) and the host no-allocation test.
//  - PureOp: a pure function; each vector is {inputs, outputs}. Dom per input word
//    says how the generator draws it (edge values plus seeded random).
//  - SeqOp: a stateful object (a control law); reset() once, then step() per vector
//    in order, so a recorded closed-loop run is replayed exactly.
// Adding a function is one table line; a new argument or result type needs a Codec.
// Firmware style: no heap, no exceptions, no floating point; usable on host and target.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <type_traits>
#include <utility>

#include "fixed/fixed.hpp"

namespace golden {

using Word = std::int32_t;
inline constexpr std::size_t kMaxWords = 24;  ///< per side (inputs or outputs) of one vector

// ------------------------------------------------------------------ codecs

template <class T>
struct Codec;  // static constexpr std::size_t words; static T get(const Word*); static void put(Word*, T)

namespace detail {
[[nodiscard]] constexpr std::int64_t get64(const Word* w) noexcept {
  return static_cast<std::int64_t>((static_cast<std::uint64_t>(static_cast<std::uint32_t>(w[1])) << 32) |
                                   static_cast<std::uint32_t>(w[0]));
}
constexpr void put64(Word* w, std::int64_t v) noexcept {
  const auto u = static_cast<std::uint64_t>(v);
  w[0] = static_cast<Word>(static_cast<std::uint32_t>(u));
  w[1] = static_cast<Word>(static_cast<std::uint32_t>(u >> 32));
}
}  // namespace detail

/// Integers up to 32 bits (int8_t .. uint32_t, int, long on arm-none-eabi), one word.
template <class T>
  requires(std::is_integral_v<T> && !std::is_same_v<T, bool> && sizeof(T) <= 4)
struct Codec<T> {
  static constexpr std::size_t words = 1;
  [[nodiscard]] static constexpr T get(const Word* w) noexcept { return static_cast<T>(w[0]); }
  static constexpr void put(Word* w, T v) noexcept { w[0] = static_cast<Word>(v); }
};
/// 64-bit integers, two words (low first).
template <class T>
  requires(std::is_integral_v<T> && sizeof(T) == 8)
struct Codec<T> {
  static constexpr std::size_t words = 2;
  [[nodiscard]] static constexpr T get(const Word* w) noexcept { return static_cast<T>(detail::get64(w)); }
  static constexpr void put(Word* w, T v) noexcept { detail::put64(w, static_cast<std::int64_t>(v)); }
};
/// Enumerations, as their underlying integer.
template <class T>
  requires std::is_enum_v<T>
struct Codec<T> {
  using U = std::underlying_type_t<T>;
  static constexpr std::size_t words = Codec<U>::words;
  [[nodiscard]] static constexpr T get(const Word* w) noexcept { return static_cast<T>(Codec<U>::get(w)); }
  static constexpr void put(Word* w, T v) noexcept { Codec<U>::put(w, static_cast<U>(v)); }
};
template <>
struct Codec<bool> {
  static constexpr std::size_t words = 1;
  [[nodiscard]] static constexpr bool get(const Word* w) noexcept { return (w[0] & 1) != 0; }
  static constexpr void put(Word* w, bool v) noexcept { w[0] = v ? 1 : 0; }
};
/// Arrays, element after element.
template <class T, std::size_t N>
struct Codec<std::array<T, N>> {
  static constexpr std::size_t words = N * Codec<T>::words;
  [[nodiscard]] static constexpr std::array<T, N> get(const Word* w) noexcept {
    std::array<T, N> a{};
    for (std::size_t i = 0; i < N; ++i) a[i] = Codec<T>::get(w + i * Codec<T>::words);
    return a;
  }
  static constexpr void put(Word* w, const std::array<T, N>& a) noexcept {
    for (std::size_t i = 0; i < N; ++i) Codec<T>::put(w + i * Codec<T>::words, a[i]);
  }
};
template <int F>
struct Codec<fx::Q<F>> {
  static constexpr std::size_t words = 1;
  [[nodiscard]] static constexpr fx::Q<F> get(const Word* w) noexcept { return fx::Q<F>::from_raw(w[0]); }
  static constexpr void put(Word* w, fx::Q<F> v) noexcept { w[0] = v.raw; }
};
template <int F>
struct Codec<fx::Wide<F>> {
  static constexpr std::size_t words = 2;
  [[nodiscard]] static constexpr fx::Wide<F> get(const Word* w) noexcept { return fx::Wide<F>::from_raw(detail::get64(w)); }
  static constexpr void put(Word* w, fx::Wide<F> v) noexcept { detail::put64(w, v.raw); }
};
template <>
struct Codec<fx::Pos> {
  static constexpr std::size_t words = 2;
  [[nodiscard]] static constexpr fx::Pos get(const Word* w) noexcept { return fx::Pos::from_raw(detail::get64(w)); }
  static constexpr void put(Word* w, fx::Pos v) noexcept { detail::put64(w, v.raw); }
};

/// Codec for a struct of fields that all have codecs: list the members once.
///   template <> struct golden::Codec<fx::CosSin> : golden::Fields<&fx::CosSin::cos, &fx::CosSin::sin> {};
namespace detail {
template <class P>
struct MemberOf;
template <class S, class T>
struct MemberOf<T S::*> {
  using cls = S;
  using type = T;
};
template <auto First, auto... Rest>
struct ClassOf {
  using type = typename MemberOf<decltype(First)>::cls;
};
}  // namespace detail

template <auto... M>
struct Fields {
  using S = typename detail::ClassOf<M...>::type;
  static constexpr std::size_t words = (Codec<typename detail::MemberOf<decltype(M)>::type>::words + ... + 0);
  [[nodiscard]] static constexpr S get(const Word* w) noexcept {
    S s{};
    std::size_t off = 0;
    ((s.*M = Codec<typename detail::MemberOf<decltype(M)>::type>::get(w + off),
      off += Codec<typename detail::MemberOf<decltype(M)>::type>::words),
     ...);
    return s;
  }
  static constexpr void put(Word* w, const S& s) noexcept {
    std::size_t off = 0;
    ((Codec<typename detail::MemberOf<decltype(M)>::type>::put(w + off, s.*M),
      off += Codec<typename detail::MemberOf<decltype(M)>::type>::words),
     ...);
  }
};

// ------------------------------------------------------------------ input domains

/// How the generator draws one input word (host side; the target ignores it). Every
/// domain also yields its edge values (0, +-1, extremes) in a share of the vectors.
enum class Dom : std::uint8_t {
  kAny,    ///< uniform 32-bit pattern
  kMag,    ///< log-uniform magnitude 2^0..2^31, random sign: every scale equally often
  kPos,    ///< as kMag, non-negative
  kSmall,  ///< log-uniform magnitude below 2^12, random sign (e.g. the high word of nearby Pos)
  kHi32,   ///< high word of an int64 near the int32 range: mostly 0 or -1, else small
  kShift,  ///< small integer in [-40, 40] (shift and exponent arguments)
  kBool,   ///< 0 or 1
};

// ------------------------------------------------------------------ ops

using PureFn = void (*)(const Word* in, Word* out) noexcept;

struct PureOp {
  const char* name;
  std::uint8_t n_in;
  std::uint8_t n_out;
  std::array<Dom, kMaxWords> dom;
  PureFn fn;
};

template <auto Fn>
struct Adapt;
template <class R, class... A, R (*Fn)(A...) noexcept>
struct Adapt<Fn> {
  static constexpr std::size_t n_in = (Codec<std::remove_cvref_t<A>>::words + ... + 0);
  static constexpr std::size_t n_out = Codec<R>::words;
  static_assert(n_in <= kMaxWords && n_out <= kMaxWords, "golden: raise kMaxWords");

  static void call(const Word* in, Word* out) noexcept { call_impl(in, out, std::index_sequence_for<A...>{}); }

 private:
  static constexpr std::array<std::size_t, sizeof...(A) + 1> offsets() noexcept {
    std::array<std::size_t, sizeof...(A) + 1> off{};
    std::size_t i = 0;
    std::size_t acc = 0;
    ((off[i++] = acc, acc += Codec<std::remove_cvref_t<A>>::words), ...);
    off[i] = acc;
    return off;
  }
  template <std::size_t... I>
  static void call_impl(const Word* in, Word* out, std::index_sequence<I...>) noexcept {
    constexpr auto off = offsets();
    static_cast<void>(off);
    Codec<R>::put(out, Fn(Codec<std::remove_cvref_t<A>>::get(in + off[I])...));
  }
};

/// One table entry: golden::pure<&fn_or_+[](..) noexcept {..}, Dom per input word...>("name").
template <auto Fn, Dom... D>
[[nodiscard]] constexpr PureOp pure(const char* name) noexcept {
  using A = Adapt<Fn>;
  static_assert(sizeof...(D) == A::n_in, "golden::pure: give one Dom per input word");
  return PureOp{name, static_cast<std::uint8_t>(A::n_in), static_cast<std::uint8_t>(A::n_out),
                std::array<Dom, kMaxWords>{D...}, &A::call};
}

/// A stateful op (control law): reset() before the first vector, then step() once per
/// vector in recorded order. Both are plain functions over a static instance, so the
/// table stays constexpr; see ops_control.hpp.
struct SeqOp {
  const char* name;
  std::uint8_t n_in;
  std::uint8_t n_out;
  std::array<Dom, kMaxWords> dom;
  void (*reset)() noexcept;
  PureFn step;
};

/// One table entry for a stateful op: Step is a function (decoded inputs -> result)
/// over a static instance that Reset re-initialises; Dom per input word as for pure().
template <auto Step, auto Reset, Dom... D>
[[nodiscard]] constexpr SeqOp seq(const char* name) noexcept {
  using A = Adapt<Step>;
  static_assert(sizeof...(D) == A::n_in, "golden::seq: give one Dom per input word");
  return SeqOp{name, static_cast<std::uint8_t>(A::n_in), static_cast<std::uint8_t>(A::n_out),
               std::array<Dom, kMaxWords>{D...}, Reset, &A::call};
}

/// The same with every input word drawn as `All` (ops normally fed by a recorded run).
template <auto Step, auto Reset, Dom All>
[[nodiscard]] constexpr SeqOp seq_all(const char* name) noexcept {
  using A = Adapt<Step>;
  std::array<Dom, kMaxWords> dom{};
  for (auto& d : dom) d = All;
  return SeqOp{name, static_cast<std::uint8_t>(A::n_in), static_cast<std::uint8_t>(A::n_out), dom, Reset, &A::call};
}

// ------------------------------------------------------------------ recorded data

/// Vectors for one op: count records of n_in input words then n_out output words.
struct Set {
  const char* name;
  std::uint8_t n_in;
  std::uint8_t n_out;
  std::uint32_t count;
  const Word* data;
};

struct Group {
  const char* name;
  const PureOp* pure;
  std::size_t n_pure;
  const SeqOp* seq;
  std::size_t n_seq;
};

[[nodiscard]] constexpr bool same_name(const char* a, const char* b) noexcept {
  while (*a != '\0' && *a == *b) {
    ++a;
    ++b;
  }
  return *a == *b;
}

// ------------------------------------------------------------------ checking

/// Outcome of checking one set.
struct SetResult {
  std::uint32_t checked;
  std::uint32_t mismatches;
  std::uint32_t first_bad;   ///< index of the first mismatching vector (if any)
  std::uint32_t instr_min;   ///< per call, when the platform counts instructions
  std::uint32_t instr_max;
  std::uint64_t instr_sum;
};

/// Platform: static std::uint32_t begin(); static std::uint32_t end(std::uint32_t)
/// (an instruction or cycle counter; may return 0), and static void report_mismatch(
/// const Set&, std::uint32_t index, const Word* got) for diagnostics.
template <class Platform, class Op>
SetResult check_set(const Op& op, const Set& set) noexcept {
  SetResult r{0, 0, 0, 0xFFFFFFFFU, 0, 0};
  if (set.n_in != op.n_in || set.n_out != op.n_out) {
    r.mismatches = 1;
    return r;
  }
  if constexpr (std::is_same_v<Op, SeqOp>) op.reset();
  const std::size_t stride = std::size_t{set.n_in} + set.n_out;
  for (std::uint32_t k = 0; k < set.count; ++k) {
    const Word* in = set.data + k * stride;
    const Word* want = in + set.n_in;
    Word got[kMaxWords] = {};
    const std::uint32_t t = Platform::begin();
    if constexpr (std::is_same_v<Op, SeqOp>) {
      op.step(in, got);
    } else {
      op.fn(in, got);
    }
    const std::uint32_t n = Platform::end(t);
    if (n < r.instr_min) r.instr_min = n;
    if (n > r.instr_max) r.instr_max = n;
    r.instr_sum += n;
    bool same = true;
    for (std::size_t i = 0; i < set.n_out; ++i) same = same && (got[i] == want[i]);
    if (!same) {
      if (r.mismatches == 0) {
        r.first_bad = k;
        Platform::report_mismatch(set, k, got);
      }
      ++r.mismatches;
    }
    ++r.checked;
  }
  return r;
}

}  // namespace golden
