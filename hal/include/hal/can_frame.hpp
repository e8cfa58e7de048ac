// A classical CAN frame as the HAL and the protocol layer exchange it.
// Plain data: no heap, trivially copyable, identical on host and target.
#pragma once

#include <array>
#include <cstdint>

namespace hal {

/// Classical CAN: 11-bit standard or 29-bit extended identifier, 0..8 data bytes.
struct CanFrame {
  static constexpr std::uint8_t max_len = 8;
  static constexpr std::uint32_t std_id_mask = 0x7FFu;
  static constexpr std::uint32_t ext_id_mask = 0x1FFFFFFFu;

  std::uint32_t id{0};       ///< 11-bit (or 29-bit when `extended`) identifier
  std::uint8_t len{0};       ///< data length code, 0..8
  bool extended{false};      ///< 29-bit identifier
  bool remote{false};        ///< remote transmission request (never used by the protocol)
  /// Payload; word-aligned, so that a codec may move it as two 32-bit words (one load or
  /// store each on every Cortex-M, which an unaligned buffer would not allow on ARMv6-M).
  alignas(4) std::array<std::uint8_t, max_len> data{};

  friend constexpr bool operator==(const CanFrame&, const CanFrame&) = default;
};

}  // namespace hal
