// Little-endian (Intel) bit packing of CAN payloads.
//
// Contract: a payload of n <= 8 bytes is one unsigned 64-bit word w with byte j holding
// bits 8j..8j+7 of w (Intel byte order, DBC "@1"). A signal of `len` bits starting at
// bit `start` occupies bits start..start+len-1 of w; signed signals are two's
// complement of width len. Every function is constexpr, noexcept and total: shifts are
// guarded so no input reaches undefined behaviour. Callers pass start + len <= 64 and
// 1 <= len <= 63 (all layouts in this protocol are compile-time constants).
#pragma once

#include <array>
#include <bit>
#include <cstdint>
#include <type_traits>

#include "hal/can_frame.hpp"

namespace proto::bits {

/// The first `len` bytes of `d` as a little-endian word; bytes at index >= len are
/// ignored (a received frame's unused bytes may hold anything).
[[nodiscard]] constexpr std::uint64_t load_le(const std::array<std::uint8_t, 8>& d, std::uint8_t len) noexcept {
  // Two 32-bit halves: the same word, without a 64-bit shift per byte (Cortex-M).
  std::uint32_t lo = 0, hi = 0;
  for (unsigned j = 0; j < 4u && j < len; ++j) lo |= std::uint32_t{d[j]} << (8u * j);
  for (unsigned j = 4; j < 8u && j < len; ++j) hi |= std::uint32_t{d[j]} << (8u * (j - 4u));
  return (std::uint64_t{hi} << 32) | lo;
}

/// Store the low `len` bytes of `w` into `d`; bytes at index >= len are zeroed.
constexpr void store_le(std::uint64_t w, std::array<std::uint8_t, 8>& d, std::uint8_t len) noexcept {
  const auto lo = static_cast<std::uint32_t>(w), hi = static_cast<std::uint32_t>(w >> 32);
  for (unsigned j = 0; j < 4u; ++j) d[j] = j < len ? static_cast<std::uint8_t>(lo >> (8u * j)) : std::uint8_t{0};
  for (unsigned j = 4; j < 8u; ++j) d[j] = j < len ? static_cast<std::uint8_t>(hi >> (8u * (j - 4u))) : std::uint8_t{0};
}

static_assert(std::endian::native == std::endian::little, "payload words assume a little-endian CPU");

/// A 32-bit word that may alias the payload bytes (GCC/Clang `may_alias`: reading a
/// byte array through it is defined, as through unsigned char).
using alias_u32 = std::uint32_t __attribute__((may_alias));

/// A frame's payload as its two little-endian 32-bit words (bytes 0..3, 4..7), read
/// with two word loads: hal::CanFrame::data is word-aligned (a std::bit_cast or memcpy
/// of the byte array becomes a memcpy call on ARMv6-M, which has no unaligned access).
[[nodiscard]] constexpr std::array<std::uint32_t, 2> payload_words(const hal::CanFrame& f) noexcept {
  if (std::is_constant_evaluated()) return std::bit_cast<std::array<std::uint32_t, 2>>(f.data);
  const auto* w = static_cast<const alias_u32*>(__builtin_assume_aligned(f.data.data(), 4));
  return {w[0], w[1]};
}

/// Write the payload as two little-endian 32-bit words (two word stores).
constexpr void set_payload_words(hal::CanFrame& f, std::uint32_t lo, std::uint32_t hi) noexcept {
  if (std::is_constant_evaluated()) {
    f.data = std::bit_cast<std::array<std::uint8_t, 8>>(std::array<std::uint32_t, 2>{lo, hi});
    return;
  }
  auto* w = static_cast<alias_u32*>(__builtin_assume_aligned(f.data.data(), 4));
  w[0] = lo;
  w[1] = hi;
}

/// Mask of the low `bytes` bytes of a 32-bit word (bytes >= 4: all).
[[nodiscard]] constexpr std::uint32_t byte_mask32(unsigned bytes) noexcept {
  return bytes >= 4u ? 0xFFFFFFFFu : (std::uint32_t{1} << (8u * bytes)) - 1u;
}

/// load_le(f.data, f.len) from the payload's two words (no loop over the bytes).
[[nodiscard]] constexpr std::uint64_t load_frame(const hal::CanFrame& f) noexcept {
  const std::array<std::uint32_t, 2> w = payload_words(f);
  const std::uint32_t lo = w[0] & byte_mask32(f.len);
  const std::uint32_t hi = f.len <= 4u ? 0u : w[1] & byte_mask32(f.len - 4u);
  return (std::uint64_t{hi} << 32) | lo;
}

/// store_le(w, f.data, f.len) as two word stores.
constexpr void store_frame(std::uint64_t w, hal::CanFrame& f) noexcept {
  const std::uint32_t lo = static_cast<std::uint32_t>(w) & byte_mask32(f.len);
  const std::uint32_t hi = f.len <= 4u ? 0u : static_cast<std::uint32_t>(w >> 32) & byte_mask32(f.len - 4u);
  set_payload_words(f, lo, hi);
}

[[nodiscard]] constexpr std::uint64_t mask(unsigned len) noexcept {
  return len >= 64u ? ~std::uint64_t{0} : (std::uint64_t{1} << len) - 1u;
}

/// Unsigned field.
[[nodiscard]] constexpr std::uint64_t get_u(std::uint64_t w, unsigned start, unsigned len) noexcept {
  return start >= 64u ? 0u : (w >> start) & mask(len);
}

/// Two's-complement field of width len, sign-extended.
[[nodiscard]] constexpr std::int64_t get_s(std::uint64_t w, unsigned start, unsigned len) noexcept {
  const std::uint64_t u = get_u(w, start, len);
  const std::uint64_t sign = std::uint64_t{1} << (len - 1u);
  return static_cast<std::int64_t>(u ^ sign) - static_cast<std::int64_t>(sign);
}

/// Write the low len bits of v (signed values: their two's-complement bits).
constexpr void put(std::uint64_t& w, unsigned start, unsigned len, std::uint64_t v) noexcept {
  if (start >= 64u) return;
  const std::uint64_t m = mask(len) << start;
  w = (w & ~m) | ((v << start) & m);
}
constexpr void put_s(std::uint64_t& w, unsigned start, unsigned len, std::int64_t v) noexcept {
  put(w, start, len, static_cast<std::uint64_t>(v));
}

}  // namespace proto::bits
