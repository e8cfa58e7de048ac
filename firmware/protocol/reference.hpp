// Check value of the formation's shared reference (docs/protocol.md, "Reference check").
//
// Nodes that track the reference (gain cases 2-4) must agree on it bit for bit; a
// follower also reconstructs its lead's absolute state from the lead's deviation frame
// and the reference, so a mismatch silently corrupts the spacing error. Each node
// computes reference_check() over its own configuration and compares it with the
// RefCheck frames it receives; a difference (or another protocol_version) is a
// reference mismatch (fault::ref_mismatch).
//
// The check is CRC-32 (ISO-HDLC: poly 0x04C11DB7 reflected, init and xorout
// 0xFFFFFFFF; check("123456789") = 0xCBF43926) over the canonical serialization below,
// every field little-endian. constexpr, noexcept, bitwise (no table): ~8 shifts per
// input byte, 46 bytes for reference_check, meant to run at configuration time.
#pragma once

#include <cstddef>
#include <cstdint>

#include "fixed/fixed.hpp"
#include "protocol/messages.hpp"

namespace proto {

class Crc32 {
 public:
  constexpr Crc32& add_byte(std::uint8_t b) noexcept {
    crc_ ^= b;
    for (int i = 0; i < 8; ++i) crc_ = (crc_ >> 1) ^ (0xEDB88320u & (0u - (crc_ & 1u)));
    return *this;
  }
  constexpr Crc32& add_bytes(const std::uint8_t* p, std::size_t n) noexcept {
    for (std::size_t i = 0; i < n; ++i) add_byte(p[i]);
    return *this;
  }
  constexpr Crc32& add_u32(std::uint32_t v) noexcept {
    for (int i = 0; i < 4; ++i) add_byte(static_cast<std::uint8_t>(v >> (8 * i)));
    return *this;
  }
  constexpr Crc32& add_i32(std::int32_t v) noexcept { return add_u32(static_cast<std::uint32_t>(v)); }
  constexpr Crc32& add_i64(std::int64_t v) noexcept {
    const auto u = static_cast<std::uint64_t>(v);
    add_u32(static_cast<std::uint32_t>(u));
    return add_u32(static_cast<std::uint32_t>(u >> 32));
  }
  [[nodiscard]] constexpr std::uint32_t value() const noexcept { return crc_ ^ 0xFFFFFFFFu; }

 private:
  std::uint32_t crc_{0xFFFFFFFFu};
};

/// The shared reference x_r(t) = x0 + vx0 t + ax t^2 / 2 (and y), t = (tick - t0_tick)
/// * period, plus the deviation-frame scale every node must share.
struct ReferenceDesc {
  fx::Pos x0{};
  fx::Pos y0{};
  fx::Vel vx0{};
  fx::Vel vy0{};
  fx::Accel ax{};
  fx::Accel ay{};
  std::uint32_t t0_tick{0};     ///< SYNC tick at which t = 0
  std::uint32_t period_us{0};   ///< control period
  DevScale scale{DevScale::nondimensional()};
};

/// Canonical serialization, in this order: "FRM" (3 bytes), protocol_version (1),
/// x0, y0 (int64 raw Q31.32), vx0, vy0, ax, ay (int32 raw Q15.16), t0_tick, period_us
/// (uint32), pos_frac, vel_frac (1 byte each): 46 bytes. The formation's slot offsets
/// may be appended by the caller with further Crc32 calls (start from
/// reference_crc(desc) and finish with value()).
[[nodiscard]] constexpr Crc32 reference_crc(const ReferenceDesc& r) noexcept {
  Crc32 c;
  c.add_byte('F').add_byte('R').add_byte('M').add_byte(protocol_version);
  c.add_i64(r.x0.raw).add_i64(r.y0.raw);
  c.add_i32(r.vx0.raw).add_i32(r.vy0.raw).add_i32(r.ax.raw).add_i32(r.ay.raw);
  c.add_u32(r.t0_tick).add_u32(r.period_us);
  c.add_byte(static_cast<std::uint8_t>(r.scale.pos_frac())).add_byte(static_cast<std::uint8_t>(r.scale.vel_frac()));
  return c;
}

[[nodiscard]] constexpr std::uint32_t reference_check(const ReferenceDesc& r) noexcept { return reference_crc(r).value(); }

static_assert(Crc32{}.add_byte('1').add_byte('2').add_byte('3').add_byte('4').add_byte('5').add_byte('6')
                      .add_byte('7').add_byte('8').add_byte('9').value() == 0xCBF43926u,
              "CRC-32/ISO-HDLC check value");

}  // namespace proto
