// CAN FD for the HAL (ISO 11898-1:2015): the frame type with up to 64 data bytes and
// bit-rate switching, and the port interface of a controller that can send and receive
// it. Minimal on purpose: what a CAN FD driver (hal::stm32g4::FdCan) and a protocol
// layer carrying authenticated frames need, nothing else. Plain data, no heap.
//
// A CanFdPort is a CanPort: the classical calls keep their contract (docs/hal.md), so the
// node runs unchanged on an FD controller; send_fd()/receive_fd() add FD frames.
#pragma once

#include <array>
#include <cstdint>

#include "hal/can_frame.hpp"
#include "hal/can_port.hpp"

namespace hal {

/// A classical or FD data frame. `fd` = FD format (FDF bit): len is one of the DLC
/// lengths 0..8, 12, 16, 20, 24, 32, 48, 64; `brs` = the data phase at the data bit rate.
/// Classical (`fd` false): len 0..8, `brs` false. FD frames have no remote form.
struct CanFdFrame {
  static constexpr std::uint8_t max_len = 64;

  std::uint32_t id{0};   ///< 11-bit (or 29-bit when `extended`) identifier
  std::uint8_t len{0};   ///< data bytes (see above)
  bool extended{false};  ///< 29-bit identifier
  bool fd{true};         ///< FD format
  bool brs{true};        ///< bit-rate switch (FD only)
  bool esi{false};       ///< received only: the sender was error passive (ESI bit)
  alignas(4) std::array<std::uint8_t, max_len> data{};

  friend constexpr bool operator==(const CanFdFrame&, const CanFdFrame&) = default;
};

/// The data length code (0..15) of a length; 0xFF when `len` is not a CAN FD length.
[[nodiscard]] constexpr std::uint8_t fd_dlc(std::uint8_t len) noexcept {
  if (len <= 8) return len;
  switch (len) {
    case 12: return 9;
    case 16: return 10;
    case 20: return 11;
    case 24: return 12;
    case 32: return 13;
    case 48: return 14;
    case 64: return 15;
    default: return 0xFF;
  }
}

/// The length of a DLC (0..15) in FD format; classical frames read DLC 9..15 as 8.
[[nodiscard]] constexpr std::uint8_t fd_len(std::uint8_t dlc, bool fd) noexcept {
  constexpr std::array<std::uint8_t, 16> kLen{0, 1, 2, 3, 4, 5, 6, 7, 8, 12, 16, 20, 24, 32, 48, 64};
  if (dlc > 15) return 0;
  return fd ? kLen[dlc] : (dlc > 8 ? std::uint8_t{8} : dlc);
}

/// The smallest FD length >= `len` (for padding a payload), or 0xFF above 64.
[[nodiscard]] constexpr std::uint8_t fd_round_up(std::uint8_t len) noexcept {
  for (std::uint8_t dlc = 0; dlc < 16; ++dlc) {
    if (fd_len(dlc, true) >= len) return fd_len(dlc, true);
  }
  return 0xFF;
}

/// Well-formed for sending: identifier in range, len a valid length for the format,
/// brs only in FD format.
[[nodiscard]] constexpr bool is_valid(const CanFdFrame& f) noexcept {
  const bool id_ok = (f.id & ~(f.extended ? CanFrame::ext_id_mask : CanFrame::std_id_mask)) == 0u;
  if (!id_ok) return false;
  if (!f.fd) return f.len <= CanFrame::max_len && !f.brs;
  return fd_dlc(f.len) != 0xFF;
}

/// A CanPort that also carries FD frames. Same conventions as CanPort (noexcept, never
/// blocks, status values, protected non-virtual destructor, implementations `final`).
class CanFdPort : public CanPort {
 public:
  /// Queue `frame` (classical or FD). Returns as CanPort::send: ok, tx_full, bus_off,
  /// invalid_frame (see is_valid, or FD/BRS while the port runs without them),
  /// not_ready, io_error.
  [[nodiscard]] virtual CanStatus send_fd(const CanFdFrame& frame) noexcept = 0;

  /// Take the oldest received frame, classical or FD (`out.fd` says which). Returns as
  /// CanPort::receive: ok, empty, overrun, not_ready, io_error.
  [[nodiscard]] virtual CanStatus receive_fd(CanFdFrame& out) noexcept = 0;

 protected:
  CanFdPort() noexcept = default;
  ~CanFdPort() = default;
};

// The DLC table of ISO 11898-1:2015, checked at compile time.
static_assert(fd_dlc(64) == 15 && fd_dlc(12) == 9 && fd_dlc(9) == 0xFF && fd_len(13, true) == 32);
static_assert(fd_round_up(9) == 12 && fd_round_up(33) == 48 && fd_round_up(65) == 0xFF);

}  // namespace hal
