// Register-level, polled FDCAN driver for the STM32G4 (FDCAN1..3, RM0440 Rev 4 chapter
// 44), implementing hal::CanFdPort: classical frames for the node as it is, FD frames of
// up to 64 bytes with bit-rate switching for what needs them (authenticated state
// frames). Same shape as the bxCAN driver (hal/stm32f4): an `Io` policy (registers and
// message RAM, fdcan_regs.hpp) so host tests drive it against a model.
//
// Usage on the MCU (the board selects the FDCAN kernel clock, RCC_CCIPR.FDCANSEL,
// enables RCC_APB1ENR1.FDCANEN and puts the pins in AF9, e.g. PA11/PA12, before init()):
//     hal::stm32g4::Mmio io{hal::stm32g4::fdcan::FDCAN1_BASE, hal::stm32g4::fdcan::SRAMCAN_BASE};
//     hal::stm32g4::FdCan<hal::stm32g4::Mmio> can{io};
//     if (can.init({}) != hal::CanStatus::ok) { ... }
//
// Choices (FdCanConfig defaults) and why:
//  - Bit timing (fd_bit_timing): one prescaler for both phases, the smallest that makes
//    both bit rates exact (CiA 601-3: equal prescalers, as many quanta as possible), the
//    nominal sample point nearest 80 % and the data one nearest 75 %; SJW = phase
//    segment 2. From the 170 MHz kernel clock, 500 kbit/s nominal and 2 Mbit/s data:
//    prescaler 5, nominal 68 tq (TSEG1 53, TSEG2 14, sample point 79.4 %), data 17 tq
//    (TSEG1 12, TSEG2 4, 76.5 %); NBTP = 0x1A04340D, DBTP = 0x00840B33 (TDC on).
//  - Transmitter delay compensation: on for data bit rates of 1 Mbit/s and more (the
//    loop delay of a transceiver, ~100-200 ns, is a large part of a data bit there),
//    TDCO = prescaler x (1 + TSEG1), the secondary sample point at the data sample point.
//  - Message RAM (§44.3.3, fixed on the G4): the driver zeroes it at init, uses the Tx
//    buffers as a FIFO (TXBC.TFQM = 0, so equal identifiers keep their send order) and
//    both Rx FIFOs in blocking mode (a full FIFO drops the new frame and flags it lost:
//    receive() reports overrun once per loss event).
//  - Filters: one classic (id/mask) filter element per CanFilter, in the standard list
//    (28 elements) or the extended list (8 elements) by format, alternating FIFO 0 and
//    FIFO 1 like the bxCAN driver; non-matching frames are rejected (RXGFC.ANFS/ANFE).
//    The empty list accepts every frame into FIFO 0. filter_capacity() is 28; a list
//    with more than 8 extended filters is too_many_filters as well. Remote frames pass
//    like data frames (the RTR bit is not compared, can_port.hpp).
//  - Bus-off: the controller sets CCCR.INIT itself. With auto_bus_off_recovery (the
//    default) the driver clears INIT the next time send()/receive() runs, which starts
//    the recovery sequence of 129 x 11 recessive bits; meanwhile state() is bus_off and
//    send() returns bus_off. recover() does the same by hand.
//  - Polled: no interrupts (IE = 0). PSR's error codes (LEC, DLEC for the data phase)
//    are sampled when the port is used; a read of PSR resets them, so state() and
//    counters() keep what they read for the next sample. LEC-based counts are lower
//    bounds, as for bxCAN.
//  - Bounded waits: INIT changes cross into the CAN clock domain; each wait polls at most
//    mode_timeout_polls times and fails with timeout. Unlike bxCAN, leaving INIT does not
//    wait for the bus: the node integrates (11 recessive bits) on its own, so a missing
//    bus shows as frames that stay pending (tx_full once the 3 buffers are used).
// Cost: send()/send_fd() 4 register accesses + 2 + ceil(len/4) RAM writes; receive()
// 3-4 register accesses + 2 + ceil(len/4) RAM reads; init() zeroes 212 RAM words.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

#include "hal/can_fd.hpp"
#include "hal/can_port.hpp"
#include "hal/stm32g4/fdcan_regs.hpp"

namespace hal::stm32g4 {

/// One phase's bit timing in time quanta. prescaler == 0: not achievable.
struct PhaseTiming {
  std::uint16_t prescaler{0};  ///< tq = prescaler / f_kernel
  std::uint16_t tseg1{0};      ///< propagation + phase segment 1 (nominal 2..256, data 1..32)
  std::uint8_t tseg2{0};       ///< phase segment 2 (nominal 1..128, data 1..16)
  std::uint8_t sjw{0};         ///< resynchronisation jump width (<= tseg2)

  [[nodiscard]] constexpr std::uint32_t quanta() const noexcept { return 1u + tseg1 + tseg2; }
  [[nodiscard]] constexpr std::uint32_t sample_point_permille() const noexcept {
    return quanta() == 0 ? 0 : (1000u * (1u + tseg1) + quanta() / 2u) / quanta();
  }
  friend constexpr bool operator==(const PhaseTiming&, const PhaseTiming&) = default;
};

struct FdTiming {
  PhaseTiming nominal{};
  PhaseTiming data{};      ///< prescaler 0 when there is no data phase (data_bitrate 0)
  bool tdc{false};         ///< transmitter delay compensation on
  std::uint8_t tdco{0};    ///< its offset in minimum time quanta (0..127)
  [[nodiscard]] constexpr bool valid() const noexcept { return nominal.prescaler != 0; }
  friend constexpr bool operator==(const FdTiming&, const FdTiming&) = default;
};

namespace detail {
[[nodiscard]] constexpr PhaseTiming segments(std::uint32_t prescaler, std::uint32_t tq, std::uint32_t target_permille,
                                             std::uint32_t ts1_min, std::uint32_t ts1_max, std::uint32_t ts2_max,
                                             std::uint32_t sjw_max) noexcept {
  const std::uint32_t at = (tq * target_permille + 500u) / 1000u;  // sample after quantum `at`
  std::uint32_t ts1 = at > 1u ? at - 1u : 1u;
  if (ts1 > ts1_max) ts1 = ts1_max;
  if (ts1 + 2u > tq) ts1 = tq - 2u;                 // ts2 >= 1
  if (tq - 1u - ts1 > ts2_max) ts1 = tq - 1u - ts2_max;
  const std::uint32_t ts2 = tq - 1u - ts1;
  if (ts1 < ts1_min || ts1 > ts1_max || ts2 < 1u || ts2 > ts2_max) return {};
  return {static_cast<std::uint16_t>(prescaler), static_cast<std::uint16_t>(ts1), static_cast<std::uint8_t>(ts2),
          static_cast<std::uint8_t>(ts2 < sjw_max ? ts2 : sjw_max)};
}
}  // namespace detail

/// Nominal and data timing from kernel clock `f_hz` (see the file comment). data_bps 0:
/// classical CAN, nominal only (prescaler 1..512). Exact bit rates only. Returns an
/// invalid timing (nominal.prescaler 0) when impossible: nominal above 1 Mbit/s, data
/// below the nominal rate or above 8 Mbit/s, no common prescaler, TDCO above 127.
/// Cost: at most 512 iterations with two divisions each; meant for constexpr or init().
[[nodiscard]] constexpr FdTiming fd_bit_timing(std::uint32_t f_hz, std::uint32_t nominal_bps, std::uint32_t data_bps,
                                               std::uint32_t nominal_permille = 800,
                                               std::uint32_t data_permille = 750) noexcept {
  if (f_hz == 0 || nominal_bps == 0 || nominal_bps > 1'000'000) return {};
  if (data_bps != 0 && (data_bps < nominal_bps || data_bps > 8'000'000)) return {};
  const std::uint32_t max_p = data_bps == 0 ? 512u : 32u;  // NBRP 9 bits, DBRP 5 bits
  for (std::uint32_t p = 1; p <= max_p; ++p) {
    if (f_hz % p != 0u) continue;
    const std::uint32_t tq_hz = f_hz / p;
    if (tq_hz % nominal_bps != 0u) continue;
    const std::uint32_t n = tq_hz / nominal_bps;
    if (n < 8u || n > 385u) continue;
    FdTiming t{};
    t.nominal = detail::segments(p, n, nominal_permille, 2, 256, 128, 128);
    if (t.nominal.prescaler == 0) continue;
    if (data_bps == 0) return t;
    if (tq_hz % data_bps != 0u) continue;
    const std::uint32_t d = tq_hz / data_bps;
    if (d < 5u || d > 49u) continue;
    t.data = detail::segments(p, d, data_permille, 1, 32, 16, 16);
    if (t.data.prescaler == 0) continue;
    if (data_bps >= 1'000'000) {
      const std::uint32_t tdco = p * (1u + t.data.tseg1);
      if (tdco > 127u) return {};
      t.tdc = true;
      t.tdco = static_cast<std::uint8_t>(tdco);
    }
    return t;
  }
  return {};
}

/// NBTP and DBTP values of a timing (precondition: t.valid(); DBTP of a timing without
/// data phase is DBTP's reset value).
[[nodiscard]] constexpr std::uint32_t nbtp_value(const FdTiming& t) noexcept {
  const PhaseTiming& n = t.nominal;
  return ((static_cast<std::uint32_t>(n.tseg2) - 1u) << fdcan::NBTP_NTSEG2_shift) |
         ((static_cast<std::uint32_t>(n.tseg1) - 1u) << fdcan::NBTP_NTSEG1_shift) |
         ((static_cast<std::uint32_t>(n.prescaler) - 1u) << fdcan::NBTP_NBRP_shift) |
         ((static_cast<std::uint32_t>(n.sjw) - 1u) << fdcan::NBTP_NSJW_shift);
}
[[nodiscard]] constexpr std::uint32_t dbtp_value(const FdTiming& t) noexcept {
  const PhaseTiming& d = t.data;
  if (d.prescaler == 0) return fdcan::DBTP_reset_value;
  return ((static_cast<std::uint32_t>(d.sjw) - 1u) << fdcan::DBTP_DSJW_shift) |
         ((static_cast<std::uint32_t>(d.tseg2) - 1u) << fdcan::DBTP_DTSEG2_shift) |
         ((static_cast<std::uint32_t>(d.tseg1) - 1u) << fdcan::DBTP_DTSEG1_shift) |
         ((static_cast<std::uint32_t>(d.prescaler) - 1u) << fdcan::DBTP_DBRP_shift) | (t.tdc ? fdcan::DBTP_TDC : 0u);
}

/// Element word 0 (identifier, XTD, RTR) of a Tx element and of a filter comparison.
[[nodiscard]] constexpr std::uint32_t element_id(std::uint32_t id, bool extended, bool remote) noexcept {
  return (extended ? (id & CanFrame::ext_id_mask) | fdcan::E0_XTD : (id & CanFrame::std_id_mask) << fdcan::E0_STD_shift) |
         (remote ? fdcan::E0_RTR : 0u);
}

/// The filter element words for `f` in FIFO `fifo` (standard: one word, extended: two).
struct FilterElement {
  std::uint32_t w0{0};
  std::uint32_t w1{0};
};
[[nodiscard]] constexpr FilterElement filter_element(const CanFilter& f, std::uint32_t fifo) noexcept {
  const std::uint32_t fec = fifo == 0 ? fdcan::FEC_fifo0 : fdcan::FEC_fifo1;
  if (!f.extended) {
    return {(fdcan::FT_classic << fdcan::SF_SFT_shift) | (fec << fdcan::SF_SFEC_shift) |
                ((f.id & CanFrame::std_id_mask) << fdcan::SF_SFID1_shift) | ((f.mask & CanFrame::std_id_mask) << fdcan::SF_SFID2_shift),
            0u};
  }
  return {(fec << fdcan::EF0_EFEC_shift) | (f.id & CanFrame::ext_id_mask),
          (fdcan::FT_classic << fdcan::EF1_EFT_shift) | (f.mask & CanFrame::ext_id_mask)};
}

struct FdCanConfig {
  std::uint32_t kernel_hz{170'000'000};   ///< FDCAN kernel clock (RCC_CCIPR.FDCANSEL), CKDIV = 1
  std::uint32_t nominal_bitrate{500'000}; ///< arbitration phase, bit/s
  std::uint32_t data_bitrate{2'000'000};  ///< data phase of BRS frames; 0 = no bit-rate switching
  bool fd{true};                          ///< CCCR.FDOE: FD frames allowed
  bool auto_bus_off_recovery{true};       ///< clear INIT after bus-off (see the file comment)
  bool no_auto_retransmit{false};         ///< CCCR.DAR
  bool transmit_pause{false};             ///< CCCR.TXP: 2 recessive bits after each own frame
  bool protocol_exception_off{false};     ///< CCCR.PXHD: treat a res bit error as form error
  std::uint16_t nominal_sample_permille{800};
  std::uint16_t data_sample_permille{750};
  std::uint32_t mode_timeout_polls{100'000};  ///< bound of each INIT wait (>= 1)
};

template <class Io>
class FdCan final : public CanFdPort {
 public:
  static constexpr std::size_t std_filter_capacity = fdcan::std_filters;
  static constexpr std::size_t ext_filter_capacity = fdcan::ext_filters;

  /// `io` must outlive the driver. Nothing is touched until init().
  explicit FdCan(Io& io) noexcept : io_(io) {}

  /// Full initialisation: INIT + CCE, message RAM zeroed, CCCR options, NBTP / DBTP /
  /// TDCR, Tx FIFO mode, accept-all filtering, interrupts off, leave INIT. Returns ok;
  /// invalid_argument (bit rates not reachable, data_bitrate with fd off,
  /// mode_timeout_polls 0); timeout (INIT did not follow). On failure the port is
  /// not_ready and the controller stays in INIT (off the bus) if it got there.
  [[nodiscard]] CanStatus init(const FdCanConfig& cfg) noexcept {
    started_ = false;
    const FdTiming t = fd_bit_timing(cfg.kernel_hz, cfg.nominal_bitrate, cfg.data_bitrate, cfg.nominal_sample_permille,
                                     cfg.data_sample_permille);
    if (!t.valid() || cfg.mode_timeout_polls == 0 || (!cfg.fd && cfg.data_bitrate != 0)) {
      return CanStatus::invalid_argument;
    }
    cfg_ = cfg;
    timing_ = t;
    counters_ = CanCounters{};
    was_bus_off_ = false;
    pending_lec_ = 0;
    pending_dlec_ = 0;
    next_fifo_ = 0;
    if (!enter_config()) return CanStatus::timeout;
    for (std::uint32_t w = 0; w < fdcan::ram_words; ++w) io_.ram_write(w, 0u);
    io_.write(fdcan::NBTP, nbtp_value(t));
    io_.write(fdcan::DBTP, dbtp_value(t));
    io_.write(fdcan::TDCR, static_cast<std::uint32_t>(t.tdco) << fdcan::TDCR_TDCO_shift);
    io_.write(fdcan::TXBC, 0u);  // Tx FIFO mode
    io_.write(fdcan::IE, 0u);
    io_.write(fdcan::IR, 0xFFFFFFFFu);
    write_filters({});
    return leave_config() ? (started_ = true, CanStatus::ok) : CanStatus::timeout;
  }

  /// Off the bus (INIT). ok or timeout.
  [[nodiscard]] CanStatus stop() noexcept {
    started_ = false;
    io_.write(fdcan::CCCR, io_.read(fdcan::CCCR) | fdcan::CCCR_INIT);
    return wait_init(true) ? CanStatus::ok : CanStatus::timeout;
  }

  /// Start the bus-off recovery now (clears INIT after a bus-off). ok, not_ready (not
  /// started), invalid_argument (not bus-off).
  [[nodiscard]] CanStatus recover() noexcept {
    if (!started_) return CanStatus::not_ready;
    if ((read_psr() & fdcan::PSR_BO) == 0u) return CanStatus::invalid_argument;
    io_.write(fdcan::CCCR, options());
    return CanStatus::ok;
  }

  [[nodiscard]] bool started() const noexcept { return started_; }
  [[nodiscard]] const FdTiming& timing() const noexcept { return timing_; }

  /// A classical frame through the Tx FIFO. As CanPort::send.
  [[nodiscard]] CanStatus send(const CanFrame& frame) noexcept override {
    if (!is_valid(frame)) return CanStatus::invalid_frame;
    return push(element_id(frame.id, frame.extended, frame.remote), static_cast<std::uint32_t>(frame.len) << fdcan::E1_DLC_shift,
                frame.data.data(), frame.len);
  }

  /// A classical or FD frame. invalid_frame also for FD without cfg.fd, BRS without a
  /// data bit rate.
  [[nodiscard]] CanStatus send_fd(const CanFdFrame& frame) noexcept override {
    if (!is_valid(frame) || (frame.fd && !cfg_.fd) || (frame.brs && cfg_.data_bitrate == 0)) {
      return CanStatus::invalid_frame;
    }
    const std::uint32_t dlc = frame.fd ? fd_dlc(frame.len) : frame.len;
    const std::uint32_t e1 = (dlc << fdcan::E1_DLC_shift) | (frame.fd ? fdcan::E1_FDF : 0u) | (frame.brs ? fdcan::E1_BRS : 0u);
    return push(element_id(frame.id, frame.extended, false), e1, frame.data.data(), frame.len);
  }

  /// FIFO 0 and FIFO 1 in turn. ok, empty, overrun (a FIFO lost a frame: flag cleared;
  /// its queued frames follow), not_ready.
  [[nodiscard]] CanStatus receive_fd(CanFdFrame& out) noexcept override {
    if (!started_) return CanStatus::not_ready;
    (void)sample_errors();
    for (std::uint32_t k = 0; k < 2; ++k) {
      const std::uint32_t f = (next_fifo_ + k) & 1u;
      const std::uint32_t s = io_.read(fdcan::rxfs(f));
      if ((s & fdcan::RXFS_RFL) != 0u) {
        io_.write(fdcan::IR, fdcan::ir_rfl(f));  // write 1 to clear; RXFnS.RFnL follows
        ++counters_.overruns;
        ++counters_.rx_lost;
        return CanStatus::overrun;
      }
      if ((s & fdcan::RXFS_FFL_mask) == 0u) continue;
      const std::uint32_t gi = (s >> fdcan::RXFS_FGI_shift) & 0x3u;
      const std::uint32_t base = fdcan::rx_element(f, gi);
      const std::uint32_t r0 = io_.ram_read(base);
      const std::uint32_t r1 = io_.ram_read(base + 1u);
      out.extended = (r0 & fdcan::E0_XTD) != 0u;
      out.id = out.extended ? r0 & CanFrame::ext_id_mask : (r0 >> fdcan::E0_STD_shift) & CanFrame::std_id_mask;
      out.esi = (r0 & fdcan::E0_ESI) != 0u;
      remote_ = (r0 & fdcan::E0_RTR) != 0u;
      out.fd = (r1 & fdcan::E1_FDF) != 0u;
      out.brs = (r1 & fdcan::E1_BRS) != 0u;
      out.len = fd_len(static_cast<std::uint8_t>((r1 >> fdcan::E1_DLC_shift) & 0xFu), out.fd);
      const std::uint32_t words = (static_cast<std::uint32_t>(out.len) + 3u) / 4u;
      for (std::uint32_t w = 0; w < words; ++w) {
        const std::uint32_t v = io_.ram_read(base + 2u + w);
        for (std::uint32_t b = 0; b < 4u; ++b) out.data[4u * w + b] = static_cast<std::uint8_t>(v >> (8u * b));
      }
      io_.write(fdcan::rxfa(f), gi);  // release the element
      next_fifo_ = f ^ 1u;
      ++counters_.rx_frames;
      return CanStatus::ok;
    }
    return CanStatus::empty;
  }

  /// The next classical frame. An FD frame (which CanFrame cannot carry) is released
  /// and counted in rx_lost, and the call goes on to the next frame (at most one FIFO
  /// round: 6 elements). As CanPort::receive otherwise.
  [[nodiscard]] CanStatus receive(CanFrame& out) noexcept override {
    for (std::uint32_t n = 0; n <= 2u * fdcan::rx_fifo_depth; ++n) {
      CanFdFrame f{};
      const CanStatus s = receive_fd(f);
      if (s != CanStatus::ok) return s;
      if (f.fd) {
        --counters_.rx_frames;
        ++counters_.rx_lost;
        continue;
      }
      out.id = f.id;
      out.extended = f.extended;
      out.remote = remote_;
      out.len = f.len;
      for (std::uint32_t i = 0; i < CanFrame::max_len; ++i) out.data[i] = f.data[i];
      return CanStatus::ok;
    }
    return CanStatus::empty;
  }

  /// Classic filter elements, standard and extended lists by format, FIFOs alternating,
  /// non-matching frames rejected; in INIT + CCE (reception stops for a moment). ok,
  /// too_many_filters (> 28, or > 8 extended), invalid_argument, not_ready, io_error
  /// (INIT did not follow: the old filters may be partly replaced, the port stays off
  /// the bus and not_ready).
  [[nodiscard]] CanStatus set_filters(std::span<const CanFilter> filters) noexcept override {
    std::size_t n_ext = 0;
    for (const CanFilter& f : filters) {
      const std::uint32_t lim = f.extended ? CanFrame::ext_id_mask : CanFrame::std_id_mask;
      if ((f.id & ~lim) != 0u || (f.mask & ~lim) != 0u) return CanStatus::invalid_argument;
      if (f.extended) ++n_ext;
    }
    if (filters.size() > std_filter_capacity || n_ext > ext_filter_capacity) return CanStatus::too_many_filters;
    if (!started_) return CanStatus::not_ready;
    started_ = false;
    if (!enter_config()) return CanStatus::io_error;
    write_filters(filters);
    if (!leave_config()) return CanStatus::io_error;
    started_ = true;
    return CanStatus::ok;
  }

  [[nodiscard]] std::size_t filter_capacity() const noexcept override { return std_filter_capacity; }

  /// From PSR, read now: BO -> bus_off, EP -> error_passive, else error_active.
  [[nodiscard]] CanState state() const noexcept override {
    const std::uint32_t psr = read_psr();
    if ((psr & fdcan::PSR_BO) != 0u) return CanState::bus_off;
    if ((psr & fdcan::PSR_EP) != 0u) return CanState::error_passive;
    return CanState::error_active;
  }

  /// Sampled counters with TEC/REC read now (TEC 256 in bus-off; REC 128 once RP is set,
  /// ECR's REC field being 7 bits).
  [[nodiscard]] CanCounters counters() const noexcept override {
    CanCounters c = counters_;
    const std::uint32_t ecr = io_.read(fdcan::ECR);
    const bool bo = (read_psr() & fdcan::PSR_BO) != 0u;
    c.tec = static_cast<std::uint16_t>(bo ? 256u : ecr & fdcan::ECR_TEC_mask);
    const std::uint32_t rec = (ecr >> fdcan::ECR_REC_shift) & fdcan::ECR_REC_mask;
    c.rec = static_cast<std::uint16_t>((ecr & fdcan::ECR_RP) != 0u && rec < 128u ? 128u : rec);
    return c;
  }

 private:
  [[nodiscard]] std::uint32_t options() const noexcept {
    return (cfg_.fd ? fdcan::CCCR_FDOE : 0u) | (cfg_.fd && cfg_.data_bitrate != 0 ? fdcan::CCCR_BRSE : 0u) |
           (cfg_.no_auto_retransmit ? fdcan::CCCR_DAR : 0u) | (cfg_.transmit_pause ? fdcan::CCCR_TXP : 0u) |
           (cfg_.protocol_exception_off ? fdcan::CCCR_PXHD : 0u);
  }

  [[nodiscard]] bool wait_init(bool want) noexcept {
    for (std::uint32_t i = 0; i < cfg_.mode_timeout_polls; ++i) {
      if (((io_.read(fdcan::CCCR) & fdcan::CCCR_INIT) != 0u) == want) return true;
    }
    return false;
  }

  // INIT (the configuration bits of CCCR are protected: unchanged until CCE is set),
  // wait for it, then CCE with the new options (protected registers writable).
  [[nodiscard]] bool enter_config() noexcept {
    io_.write(fdcan::CCCR, (io_.read(fdcan::CCCR) & ~fdcan::CCCR_CCE) | fdcan::CCCR_INIT);
    if (!wait_init(true)) return false;
    io_.write(fdcan::CCCR, io_.read(fdcan::CCCR) | fdcan::CCCR_INIT | fdcan::CCCR_CCE);
    io_.write(fdcan::CCCR, options() | fdcan::CCCR_INIT | fdcan::CCCR_CCE);
    return true;
  }

  // Clear INIT (the hardware clears CCE with it) and wait until it reads 0.
  [[nodiscard]] bool leave_config() noexcept {
    io_.write(fdcan::CCCR, options());
    return wait_init(false);
  }

  // PSR read: LEC/DLEC reset on read, so any error code seen here is kept for the next
  // sample_errors().
  [[nodiscard]] std::uint32_t read_psr() const noexcept {
    const std::uint32_t psr = io_.read(fdcan::PSR);
    const std::uint32_t lec = psr & fdcan::PSR_LEC_mask;
    const std::uint32_t dlec = (psr >> fdcan::PSR_DLEC_shift) & fdcan::PSR_LEC_mask;
    if (lec != 0u && lec != 7u) pending_lec_ = lec;
    if (dlec != 0u && dlec != 7u) pending_dlec_ = dlec;
    return psr;
  }

  void count_lec(std::uint32_t code) noexcept {
    const auto lec = static_cast<fdcan::Lec>(code & 0x7u);
    if (lec == fdcan::Lec::none || lec == fdcan::Lec::no_change) return;
    ++counters_.error_frames;
    if (lec == fdcan::Lec::ack || lec == fdcan::Lec::bit0 || lec == fdcan::Lec::bit1) {
      ++counters_.tx_errors;
    } else {
      ++counters_.rx_errors;
    }
  }

  // Count error codes and bus-off transitions; start the recovery if configured.
  // Returns true when bus-off.
  bool sample_errors() noexcept {
    const std::uint32_t psr = io_.read(fdcan::PSR);
    count_lec(psr);
    count_lec(psr >> fdcan::PSR_DLEC_shift);
    count_lec(pending_lec_);  // codes an earlier state()/counters() read took from PSR
    count_lec(pending_dlec_);
    pending_lec_ = 0;
    pending_dlec_ = 0;
    const bool bo = (psr & fdcan::PSR_BO) != 0u;
    if (bo && !was_bus_off_) ++counters_.bus_off_events;
    was_bus_off_ = bo;
    if (bo && cfg_.auto_bus_off_recovery && (io_.read(fdcan::CCCR) & fdcan::CCCR_INIT) != 0u) {
      io_.write(fdcan::CCCR, options());  // start the recovery (129 x 11 recessive bits)
    }
    return bo;
  }

  [[nodiscard]] CanStatus push(std::uint32_t e0, std::uint32_t e1, const std::uint8_t* data, std::uint32_t len) noexcept {
    if (!started_) {
      ++counters_.tx_errors;
      return CanStatus::not_ready;
    }
    if (sample_errors()) {
      ++counters_.tx_errors;
      return CanStatus::bus_off;
    }
    const std::uint32_t q = io_.read(fdcan::TXFQS);
    if ((q & fdcan::TXFQS_TFQF) != 0u) {
      ++counters_.tx_would_block;
      return CanStatus::tx_full;
    }
    const std::uint32_t put = (q >> fdcan::TXFQS_TFQPI_shift) & 0x3u;
    const std::uint32_t base = fdcan::tx_element(put);
    io_.ram_write(base, e0);
    io_.ram_write(base + 1u, e1);
    const std::uint32_t words = (len + 3u) / 4u;
    for (std::uint32_t w = 0; w < words; ++w) {
      std::uint32_t v = 0;
      for (std::uint32_t b = 0; b < 4u; ++b) {
        const std::uint32_t i = 4u * w + b;
        if (i < len) v |= static_cast<std::uint32_t>(data[i]) << (8u * b);
      }
      io_.ram_write(base + 2u + w, v);
    }
    io_.write(fdcan::TXBAR, 1u << put);
    ++counters_.tx_frames;
    return CanStatus::ok;
  }

  // Filter elements and RXGFC; precondition: INIT + CCE.
  void write_filters(std::span<const CanFilter> filters) noexcept {
    std::uint32_t n_std = 0, n_ext = 0;
    for (std::size_t i = 0; i < filters.size(); ++i) {
      const FilterElement e = filter_element(filters[i], static_cast<std::uint32_t>(i & 1u));
      if (filters[i].extended) {
        io_.ram_write(fdcan::ram_flesa + 2u * n_ext, e.w0);
        io_.ram_write(fdcan::ram_flesa + 2u * n_ext + 1u, e.w1);
        ++n_ext;
      } else {
        io_.ram_write(fdcan::ram_flssa + n_std, e.w0);
        ++n_std;
      }
    }
    const std::uint32_t anf = filters.empty() ? fdcan::ANF_fifo0 : fdcan::ANF_reject;
    io_.write(fdcan::RXGFC, (n_std << fdcan::RXGFC_LSS_shift) | (n_ext << fdcan::RXGFC_LSE_shift) |
                                (anf << fdcan::RXGFC_ANFS_shift) | (anf << fdcan::RXGFC_ANFE_shift));
  }

  Io& io_;
  FdCanConfig cfg_{};
  FdTiming timing_{};
  CanCounters counters_{};
  mutable std::uint32_t pending_lec_{0};   // LEC / DLEC read by a const call, not yet counted
  mutable std::uint32_t pending_dlec_{0};
  std::uint32_t next_fifo_{0};
  bool started_{false};
  bool was_bus_off_{false};
  bool remote_{false};
};

// The documented values (the unit test recomputes them from the register definitions).
inline constexpr FdTiming kTiming170M500k2M = fd_bit_timing(170'000'000, 500'000, 2'000'000);
static_assert(kTiming170M500k2M.nominal == PhaseTiming{5, 53, 14, 14}, "500 kbit/s nominal at 170 MHz");
static_assert(kTiming170M500k2M.data == PhaseTiming{5, 12, 4, 4}, "2 Mbit/s data at 170 MHz");
static_assert(kTiming170M500k2M.tdc && kTiming170M500k2M.tdco == 65, "TDC offset at the data sample point");

/// FDCAN1 of the G474 image (instantiated in fdcan.cpp).
using Fdcan1 = FdCan<Mmio>;
extern template class FdCan<Mmio>;

}  // namespace hal::stm32g4
