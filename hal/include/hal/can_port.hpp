// The CAN port interface the node sees: a narrow table of operations in the style of
// Zephyr's CAN driver API. Implementations: hal::SocketCanPort (hal/linux),
// hal::fake::FakeBus<..>::Port (hal/fake), hal::stm32f4::BxCan<Io> (hal/stm32f4), and any
// port a simulator builds on top of these.
//
// Contract for every implementation:
//  - Nothing here allocates, throws or blocks; every call is noexcept and returns a
//    status value. Calls are not re-entrant: one port object is used from one thread (or
//    one interrupt priority level) at a time.
//  - Cost: send() and receive() are O(1) (SocketCAN: one system call each); set_filters()
//    is O(number of filters) and may stop reception for a moment (bxCAN: filter init mode).
//
// Why an abstract class and not a struct of function pointers: the compiler checks that
// every operation is implemented with the right signature, the table (vtable) is const
// data that lands in flash, a call costs one indirect branch exactly like a function
// pointer, and a caller holding a `final` type gets direct calls. The destructor is
// protected and non-virtual on purpose: ports are never deleted through a CanPort
// pointer (there is no heap), and a virtual destructor would make GCC emit a deleting
// destructor that drags operator delete (and with it malloc) into a Cortex-M image.
// Consequence: every implementation must be declared `final` (otherwise
// -Wnon-virtual-dtor, which the project treats as an error, fires).
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

#include "hal/can_frame.hpp"

namespace hal {

/// Result of a CAN port operation. One enum for all calls; each call lists the values
/// it can return.
enum class CanStatus : std::uint8_t {
  ok = 0,            ///< done
  tx_full,           ///< send: no transmit slot free right now (would block); retry later
  empty,             ///< receive: no frame queued (not an error)
  overrun,           ///< receive: frames were lost before the next queued one; call again
  bus_off,           ///< send: the controller is bus-off; nothing was queued
  invalid_frame,     ///< send: len > 8, or id outside the 11/29-bit range
  invalid_argument,  ///< a parameter is out of range (e.g. interface name too long)
  too_many_filters,  ///< set_filters: more filters than filter_capacity(); nothing changed
  no_device,         ///< open: the named interface / controller does not exist
  not_ready,         ///< the port is not open / not started, or the interface is down
  timeout,           ///< init: the controller did not acknowledge a mode change in time
  io_error,          ///< any other failure of the underlying driver or OS call
};

/// Human-readable name of a status (static string, never null).
[[nodiscard]] constexpr const char* to_string(CanStatus s) noexcept {
  switch (s) {
    case CanStatus::ok: return "ok";
    case CanStatus::tx_full: return "tx_full";
    case CanStatus::empty: return "empty";
    case CanStatus::overrun: return "overrun";
    case CanStatus::bus_off: return "bus_off";
    case CanStatus::invalid_frame: return "invalid_frame";
    case CanStatus::invalid_argument: return "invalid_argument";
    case CanStatus::too_many_filters: return "too_many_filters";
    case CanStatus::no_device: return "no_device";
    case CanStatus::not_ready: return "not_ready";
    case CanStatus::timeout: return "timeout";
    case CanStatus::io_error: return "io_error";
  }
  return "?";
}

/// Fault-confinement state of the controller (ISO 11898-1 §12.1.4). The "warning" level
/// (TEC or REC >= 96) is not a state: it is visible in CanCounters::tec / rec.
enum class CanState : std::uint8_t {
  error_active = 0,  ///< TEC and REC < 128: normal operation
  error_passive,     ///< TEC or REC >= 128: still sends, but with passive error flags
  bus_off,           ///< TEC > 255: off the bus until recovery (128 x 11 recessive bits)
};

[[nodiscard]] constexpr const char* to_string(CanState s) noexcept {
  switch (s) {
    case CanState::error_active: return "error_active";
    case CanState::error_passive: return "error_passive";
    case CanState::bus_off: return "bus_off";
  }
  return "?";
}

/// Acceptance filter: a frame passes when
///   (frame.id & mask) == (id & mask)  and  frame.extended == extended.
/// The identifier format is always compared, so a filter never lets a 29-bit frame
/// through as an 11-bit one. The RTR bit is not compared. A port with an empty filter
/// list accepts every frame (the state after construction).
struct CanFilter {
  std::uint32_t id{0};
  std::uint32_t mask{0};
  bool extended{false};

  friend constexpr bool operator==(const CanFilter&, const CanFilter&) = default;
};

/// True when `f` passes filter `flt` (the rule above).
[[nodiscard]] constexpr bool matches(const CanFilter& flt, const CanFrame& f) noexcept {
  return f.extended == flt.extended && ((f.id ^ flt.id) & flt.mask) == 0u;
}

/// True when `f` passes the list (an empty list passes everything).
[[nodiscard]] constexpr bool matches_any(std::span<const CanFilter> filters, const CanFrame& f) noexcept {
  if (filters.empty()) return true;
  for (const CanFilter& flt : filters) {
    if (matches(flt, f)) return true;
  }
  return false;
}

/// True when `f` is a well-formed classical CAN frame: len <= 8 and the id fits 11 bits
/// (29 when extended).
[[nodiscard]] constexpr bool is_valid(const CanFrame& f) noexcept {
  return f.len <= CanFrame::max_len &&
         (f.id & ~(f.extended ? CanFrame::ext_id_mask : CanFrame::std_id_mask)) == 0u;
}

/// Statistics since the port was opened/initialised. All counters wrap at 2^32.
struct CanCounters {
  std::uint32_t tx_frames{0};       ///< frames accepted by send() (status ok)
  std::uint32_t rx_frames{0};       ///< frames handed out by receive() (status ok)
  std::uint32_t tx_would_block{0};  ///< send() calls that returned tx_full
  std::uint32_t tx_errors{0};       ///< send() failures (bus_off, io_error, not_ready) plus
                                    ///< transmit errors the controller reported
  std::uint32_t rx_errors{0};       ///< receive errors the controller reported
  std::uint32_t error_frames{0};    ///< error events/frames reported by the controller
  std::uint32_t overruns{0};        ///< overrun events (receive() returned overrun)
  std::uint32_t rx_lost{0};         ///< frames known to be lost (>= overruns; exact where
                                    ///< the driver tells the number)
  std::uint32_t bus_off_events{0};  ///< transitions into bus-off
  std::uint16_t tec{0};             ///< transmit error counter (0..256; 256 = bus-off)
  std::uint16_t rec{0};             ///< receive error counter (0..255, 128+ = passive)
};

/// The CAN port operations. See the file comment for the contract shared by all calls.
class CanPort {
 public:
  CanPort(const CanPort&) = delete;
  CanPort& operator=(const CanPort&) = delete;

  /// Queue `frame` for transmission. Never blocks.
  /// Returns ok (queued), tx_full (no slot: retry later), bus_off, invalid_frame (see
  /// is_valid), not_ready, io_error. The frame is copied; `frame` may be reused at once.
  [[nodiscard]] virtual CanStatus send(const CanFrame& frame) noexcept = 0;

  /// Take the oldest received frame that passed the filters. Never blocks.
  /// Returns ok (`out` written), empty (`out` untouched), overrun (frames were lost
  /// before the next queued frame; reported once per loss event; `out` untouched; call
  /// again), not_ready, io_error. The port's own transmitted frames are never received.
  /// Error frames are consumed internally (they update state() and counters()).
  [[nodiscard]] virtual CanStatus receive(CanFrame& out) noexcept = 0;

  /// Replace the acceptance filters with `filters` (see CanFilter for the rule; empty =
  /// accept all). Returns ok, too_many_filters (size > filter_capacity(); old filters
  /// kept), invalid_argument (id or mask outside the 11/29-bit range), not_ready,
  /// io_error. Frames already queued are not re-filtered.
  [[nodiscard]] virtual CanStatus set_filters(std::span<const CanFilter> filters) noexcept = 0;

  /// Most filters set_filters() accepts (constant for the port's lifetime, >= 1).
  [[nodiscard]] virtual std::size_t filter_capacity() const noexcept = 0;

  /// Current fault-confinement state as last reported by the controller.
  [[nodiscard]] virtual CanState state() const noexcept = 0;

  /// Snapshot of the statistics (by value; cheap).
  [[nodiscard]] virtual CanCounters counters() const noexcept = 0;

 protected:
  CanPort() noexcept = default;
  ~CanPort() = default;  // see the file comment: protected and non-virtual on purpose
};

}  // namespace hal
