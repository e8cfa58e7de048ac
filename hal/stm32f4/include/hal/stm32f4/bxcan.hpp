// Register-level, polled bxCAN driver for CAN1 of the STM32F405/407 (Cortex-M4F, APB1
// at 42 MHz), implementing hal::CanPort. RM0090 §32 is the reference.
//
// Usage on the MCU (the board enables RCC_APB1ENR.CAN1EN (bit 25) and puts the CAN pins,
// e.g. PB8/PB9 or PA11/PA12, in alternate function 9 before init()):
//     hal::stm32f4::Mmio io{hal::stm32f4::bxcan::CAN1_BASE};
//     hal::stm32f4::BxCan<hal::stm32f4::Mmio> can{io};
//     if (can.init({}) != hal::CanStatus::ok) { ... }
// Host tests instantiate BxCan<Model> with a register model (tests/unit/hal).
//
// Choices (BxCanConfig defaults) and why:
//  - Bit timing: the nominal bit is 1 + TS1 + TS2 time quanta; the search below takes
//    the quantum count (8..25) whose sample point is nearest 87.5 % (CiA 301) with an
//    integer prescaler. At 42 MHz neither 500 kbit/s nor 1 Mbit/s allows exactly 87.5 %
//    (84 and 42 clocks per bit have no divisor 8 or 16); both get 14 tq with TS1 = 11,
//    TS2 = 2, sample point 12/14 = 85.7 %, SJW = 2 tq (= TS2, the largest allowed):
//      500 kbit/s: BRP = 6, BTR = 0x011A0005;  1 Mbit/s: BRP = 3, BTR = 0x011A0002.
//  - ABOM = 1: after bus-off the controller rejoins by itself after 128 x 11 recessive
//    bits; the node sees state() == bus_off meanwhile and its send() gets bus_off.
//  - AWUM = 1: leave sleep on bus activity (the driver never requests sleep itself).
//  - NART = 0: automatic retransmission, CAN's normal delivery guarantee.
//  - TXFP = 1: mailboxes leave in request order, so frames with the same identifier
//    keep their send order (with TXFP = 0 the lowest identifier wins, equal ones by
//    mailbox number, which can reorder them).
//  - RFLM = 0: a full FIFO is overwritten by the newest frame (for periodic state data
//    the newest matters most); FOVR is reported as CanStatus::overrun either way.
//  - Filters: one 32-bit mask-mode bank per CanFilter, banks alternate between FIFO0 and
//    FIFO1 (six hardware RX slots in total); receive() takes the two FIFOs in turn, so
//    order is kept per filter (hence per identifier) but not across filters. The empty
//    list installs one accept-all bank on FIFO0. CAN1 owns banks 0..filter_banks-1
//    (FMR.CAN2SB = filter_banks), 14 by default so CAN2 keeps the other 14.
//  - Polled: no interrupts are enabled (IER = 0). Completed transmissions and error
//    codes (ESR.LEC) are sampled whenever send() or receive() runs; counters() reports
//    what was sampled so far plus TEC/REC read live. LEC-based counts are lower bounds
//    (one per sample, however many errors happened in between): error_frames counts
//    them, tx_errors the ACK/bit errors (only a transmitter sees those) plus mailboxes
//    that ended with TERR or lost arbitration, rx_errors the stuff/form/CRC errors.
//  - Bounded waits: mode changes (INAK, SLAK) poll at most `mode_timeout_polls` times
//    and fail with CanStatus::timeout; leaving init mode needs 11 recessive bits on RX,
//    so an unpowered transceiver or a missing bus shows up as a timeout from init().
// Cost: send() 6 register accesses + up to 4 for completions; receive() 7; no loops
// except the bounded waits in init()/stop() and the O(filters) set_filters().
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

#include "hal/can_port.hpp"
#include "hal/stm32f4/bxcan_regs.hpp"

namespace hal::stm32f4 {

/// Nominal bit timing in time quanta (tq). prescaler == 0 means "not achievable".
struct BitTiming {
  std::uint16_t prescaler{0};  ///< tq = prescaler / f_pclk, 1..1024
  std::uint8_t ts1{0};         ///< propagation + phase segment 1, 1..16 tq
  std::uint8_t ts2{0};         ///< phase segment 2, 1..8 tq
  std::uint8_t sjw{0};         ///< resynchronisation jump width, 1..4 tq (<= ts2)

  [[nodiscard]] constexpr std::uint32_t quanta() const noexcept { return 1u + ts1 + ts2; }
  /// Sample point in per mille of the bit, rounded.
  [[nodiscard]] constexpr std::uint32_t sample_point_permille() const noexcept {
    return quanta() == 0 ? 0 : (1000u * (1u + ts1) + quanta() / 2u) / quanta();
  }
  friend constexpr bool operator==(const BitTiming&, const BitTiming&) = default;
};

/// The bit timing for `bitrate` from clock `pclk_hz` with the sample point nearest
/// `target_permille` (875 = 87.5 %). Exact bit rates only (no rounding of the
/// prescaler); prefers more quanta on ties. Returns prescaler == 0 when impossible
/// (including bit rates above the classical-CAN limit of 1 Mbit/s).
/// Cost: at most 18 iterations with one 32-bit division each; meant for constexpr use
/// or a one-time call in init().
[[nodiscard]] constexpr BitTiming bit_timing(std::uint32_t pclk_hz, std::uint32_t bitrate,
                                             std::uint32_t target_permille = 875) noexcept {
  BitTiming best{};
  std::uint32_t best_err = 0xFFFFFFFFu;
  if (bitrate == 0 || bitrate > 1'000'000) return best;  // classical CAN: <= 1 Mbit/s
  for (std::uint32_t tq = 25; tq >= 8; --tq) {
    const std::uint64_t clocks_per_bit_x = static_cast<std::uint64_t>(bitrate) * tq;
    if (clocks_per_bit_x > pclk_hz) continue;
    const auto per = static_cast<std::uint32_t>(clocks_per_bit_x);
    if (pclk_hz % per != 0u) continue;
    const std::uint32_t brp = pclk_hz / per;
    if (brp < 1 || brp > 1024) continue;
    // Sample at quantum 1 + ts1; then clamp into the register ranges, keeping
    // 1 + ts1 + ts2 == tq.
    const std::uint32_t at = (tq * target_permille + 500u) / 1000u;
    std::uint32_t ts1 = at > 1u ? at - 1u : 1u;
    if (ts1 > 16) ts1 = 16;
    if (ts1 > tq - 2u) ts1 = tq - 2u;   // ts2 >= 1
    if (tq - 1u - ts1 > 8) ts1 = tq - 9u;  // ts2 <= 8
    const std::uint32_t ts2 = tq - 1u - ts1;
    if (ts1 < 1 || ts1 > 16 || ts2 < 1 || ts2 > 8) continue;
    const BitTiming cand{static_cast<std::uint16_t>(brp), static_cast<std::uint8_t>(ts1), static_cast<std::uint8_t>(ts2),
                         static_cast<std::uint8_t>(ts2 < 4 ? ts2 : 4)};
    const std::uint32_t sp = cand.sample_point_permille();
    const std::uint32_t err = sp > target_permille ? sp - target_permille : target_permille - sp;
    if (err < best_err) {
      best = cand;
      best_err = err;
    }
  }
  return best;
}

/// CAN_BTR value for a timing (LBKM / SILM test modes optional). Precondition:
/// t.prescaler != 0.
[[nodiscard]] constexpr std::uint32_t btr_value(const BitTiming& t, bool loopback = false, bool silent = false) noexcept {
  return (static_cast<std::uint32_t>(t.prescaler - 1u) & 0x3FFu) |
         ((static_cast<std::uint32_t>(t.ts1 - 1u) & 0xFu) << bxcan::BTR_TS1_shift) |
         ((static_cast<std::uint32_t>(t.ts2 - 1u) & 0x7u) << bxcan::BTR_TS2_shift) |
         ((static_cast<std::uint32_t>(t.sjw - 1u) & 0x3u) << bxcan::BTR_SJW_shift) |
         (loopback ? bxcan::BTR_LBKM : 0u) | (silent ? bxcan::BTR_SILM : 0u);
}

/// The TIR/RIR (and filter FR1) encoding of an identifier: 11-bit in STID, 29-bit in
/// EXID with IDE, RTR bit for remote frames.
[[nodiscard]] constexpr std::uint32_t id_register(std::uint32_t id, bool extended, bool remote) noexcept {
  return (extended ? ((id & CanFrame::ext_id_mask) << bxcan::IR_EXID_shift) | bxcan::IR_IDE
                   : (id & CanFrame::std_id_mask) << bxcan::IR_STID_shift) |
         (remote ? bxcan::IR_RTR : 0u);
}

/// FR1/FR2 of a 32-bit mask-mode bank for `f`: the identifier format (IDE) is always
/// compared, RTR never.
struct FilterBankValue {
  std::uint32_t fr1{0};
  std::uint32_t fr2{0};
};
[[nodiscard]] constexpr FilterBankValue filter_bank_value(const CanFilter& f) noexcept {
  return {id_register(f.id, f.extended, false), id_register(f.mask, f.extended, false) | bxcan::IR_IDE};
}

struct BxCanConfig {
  std::uint32_t pclk_hz{42'000'000};  ///< APB1 clock feeding the controller
  std::uint32_t bitrate{500'000};     ///< bit/s; must be exactly reachable (bit_timing)
  bool auto_bus_off_recovery{true};   ///< MCR.ABOM
  bool auto_wakeup{true};             ///< MCR.AWUM
  bool no_auto_retransmit{false};     ///< MCR.NART
  bool tx_fifo_order{true};           ///< MCR.TXFP
  bool rx_fifo_locked{false};         ///< MCR.RFLM
  bool debug_freeze{true};            ///< MCR.DBF: stop while the core is halted
  bool loopback{false};               ///< BTR.LBKM: internal loopback test mode
  bool silent{false};                 ///< BTR.SILM: listen-only test mode
  std::uint8_t filter_banks{14};      ///< banks CAN1 owns (FMR.CAN2SB), 1..28
  std::uint32_t mode_timeout_polls{100'000};  ///< bound of each mode-change wait (>= 1)
};

template <class Io>
class BxCan final : public CanPort {
 public:
  static constexpr std::uint32_t mailboxes = 3;

  /// `io` must outlive the driver. Nothing is touched until init().
  explicit BxCan(Io& io) noexcept : io_(io) {}

  /// Full initialisation: wake, enter init mode, MCR options, BTR, filters (accept all),
  /// leave init mode. Returns ok; invalid_argument (bit rate not reachable from pclk,
  /// filter_banks outside 1..28, mode_timeout_polls == 0); timeout (INAK did not set,
  /// or did not clear: no 11 recessive bits on RX). On failure the controller is left
  /// in init mode (off the bus) and the port is not_ready.
  [[nodiscard]] CanStatus init(const BxCanConfig& cfg) noexcept {
    started_ = false;
    const BitTiming t = bit_timing(cfg.pclk_hz, cfg.bitrate);
    if (t.prescaler == 0 || cfg.filter_banks < 1 || cfg.filter_banks > bxcan::filter_bank_count ||
        cfg.mode_timeout_polls == 0) {
      return CanStatus::invalid_argument;
    }
    cfg_ = cfg;
    counters_ = CanCounters{};
    was_bus_off_ = false;
    next_fifo_ = 0;
    // 1. Leave sleep, request init mode; wait INAK = 1 and SLAK = 0.
    io_.write(bxcan::MCR, (io_.read(bxcan::MCR) & ~bxcan::MCR_SLEEP) | bxcan::MCR_INRQ);
    if (!wait_msr(bxcan::MSR_INAK | bxcan::MSR_SLAK, bxcan::MSR_INAK)) return CanStatus::timeout;
    // 2. Options (INRQ kept set), then bit timing (BTR is writable only in init mode).
    io_.write(bxcan::MCR, mcr_options() | bxcan::MCR_INRQ);
    io_.write(bxcan::BTR, btr_value(t, cfg.loopback, cfg.silent));
    io_.write(bxcan::IER, 0);
    // 3. Filters: CAN1's share of the banks, accept all.
    n_filters_ = 0;
    write_filters({});
    // 4. Normal mode: clear INRQ, wait INAK = 0 (11 recessive bits seen on RX).
    io_.write(bxcan::MCR, mcr_options());
    if (!wait_msr(bxcan::MSR_INAK, 0)) return CanStatus::timeout;
    started_ = true;
    return CanStatus::ok;
  }

  /// Go off the bus (init mode). Returns ok or timeout. Pending mailboxes are aborted
  /// by the hardware's transition to init mode only if they had not started.
  [[nodiscard]] CanStatus stop() noexcept {
    started_ = false;
    io_.write(bxcan::MCR, io_.read(bxcan::MCR) | bxcan::MCR_INRQ);
    return wait_msr(bxcan::MSR_INAK, bxcan::MSR_INAK) ? CanStatus::ok : CanStatus::timeout;
  }

  [[nodiscard]] bool started() const noexcept { return started_; }

  /// Loads the lowest-numbered empty mailbox (TME), TXRQ last. ok, tx_full (all three
  /// mailboxes pending), bus_off (ESR.BOFF), invalid_frame, not_ready (not started).
  [[nodiscard]] CanStatus send(const CanFrame& frame) noexcept override {
    if (!is_valid(frame)) return CanStatus::invalid_frame;
    if (!started_) {
      ++counters_.tx_errors;
      return CanStatus::not_ready;
    }
    if (sample_errors()) {
      ++counters_.tx_errors;
      return CanStatus::bus_off;
    }
    const std::uint32_t tsr = service_tx();
    std::uint32_t m = 0;
    while (m < mailboxes && (tsr & bxcan::tsr_tme(m)) == 0u) ++m;
    if (m == mailboxes) {
      ++counters_.tx_would_block;
      return CanStatus::tx_full;
    }
    const std::uint32_t base = bxcan::tx_mailbox(m);
    io_.write(base + bxcan::TDTR, frame.len);
    io_.write(base + bxcan::TDLR, pack(frame, 0));
    io_.write(base + bxcan::TDHR, pack(frame, 4));
    io_.write(base + bxcan::TIR, id_register(frame.id, frame.extended, frame.remote) | bxcan::IR_TXRQ);
    ++counters_.tx_frames;
    return CanStatus::ok;
  }

  /// FIFO0 and FIFO1 in turn. ok (output mailbox read, then released with RFOM),
  /// empty, overrun (FOVR seen and cleared; the FIFO's frames follow), not_ready.
  [[nodiscard]] CanStatus receive(CanFrame& out) noexcept override {
    if (!started_) return CanStatus::not_ready;
    (void)sample_errors();
    (void)service_tx();
    for (std::uint32_t k = 0; k < 2; ++k) {
      const std::uint32_t f = (next_fifo_ + k) & 1u;
      const std::uint32_t rfr = io_.read(bxcan::rfr(f));
      if ((rfr & bxcan::RFR_FOVR) != 0u) {
        io_.write(bxcan::rfr(f), bxcan::RFR_FOVR | bxcan::RFR_FULL);  // write 1 to clear
        ++counters_.overruns;
        ++counters_.rx_lost;
        return CanStatus::overrun;
      }
      if ((rfr & bxcan::RFR_FMP) == 0u) continue;
      const std::uint32_t base = bxcan::rx_fifo(f);
      const std::uint32_t rir = io_.read(base + bxcan::RIR);
      const std::uint32_t rdtr = io_.read(base + bxcan::RDTR);
      const std::uint32_t lo = io_.read(base + bxcan::RDLR);
      const std::uint32_t hi = io_.read(base + bxcan::RDHR);
      io_.write(bxcan::rfr(f), bxcan::RFR_RFOM);  // release the output mailbox
      out.extended = (rir & bxcan::IR_IDE) != 0u;
      out.remote = (rir & bxcan::IR_RTR) != 0u;
      out.id = out.extended ? (rir >> bxcan::IR_EXID_shift) & CanFrame::ext_id_mask
                            : (rir >> bxcan::IR_STID_shift) & CanFrame::std_id_mask;
      const std::uint32_t dlc = rdtr & bxcan::DTR_DLC;
      out.len = static_cast<std::uint8_t>(dlc > CanFrame::max_len ? CanFrame::max_len : dlc);
      for (std::uint32_t i = 0; i < 4; ++i) {
        out.data[i] = static_cast<std::uint8_t>(lo >> (8u * i));
        out.data[4u + i] = static_cast<std::uint8_t>(hi >> (8u * i));
      }
      next_fifo_ = f ^ 1u;
      ++counters_.rx_frames;
      return CanStatus::ok;
    }
    return CanStatus::empty;
  }

  /// One 32-bit mask-mode bank per filter, in filter init mode (FINIT), banks
  /// alternating FIFO0/FIFO1. ok, too_many_filters (> filter_banks), invalid_argument,
  /// not_ready (before init()).
  [[nodiscard]] CanStatus set_filters(std::span<const CanFilter> filters) noexcept override {
    if (filters.size() > cfg_.filter_banks) return CanStatus::too_many_filters;
    for (const CanFilter& f : filters) {
      const std::uint32_t lim = f.extended ? CanFrame::ext_id_mask : CanFrame::std_id_mask;
      if ((f.id & ~lim) != 0u || (f.mask & ~lim) != 0u) return CanStatus::invalid_argument;
    }
    if (!started_) return CanStatus::not_ready;
    write_filters(filters);
    return CanStatus::ok;
  }

  [[nodiscard]] std::size_t filter_capacity() const noexcept override { return cfg_.filter_banks; }

  /// From ESR, read now: BOFF -> bus_off, EPVF -> error_passive, else error_active.
  [[nodiscard]] CanState state() const noexcept override {
    const std::uint32_t esr = io_.read(bxcan::ESR);
    if ((esr & bxcan::ESR_BOFF) != 0u) return CanState::bus_off;
    if ((esr & bxcan::ESR_EPVF) != 0u) return CanState::error_passive;
    return CanState::error_active;
  }

  /// Sampled counters (see the file comment) with TEC/REC read now (TEC = 256 in
  /// bus-off).
  [[nodiscard]] CanCounters counters() const noexcept override {
    CanCounters c = counters_;
    const std::uint32_t esr = io_.read(bxcan::ESR);
    c.tec = static_cast<std::uint16_t>((esr & bxcan::ESR_BOFF) != 0u ? 256u : (esr >> bxcan::ESR_TEC_shift) & 0xFFu);
    c.rec = static_cast<std::uint16_t>((esr >> bxcan::ESR_REC_shift) & 0xFFu);
    return c;
  }

 private:
  [[nodiscard]] std::uint32_t mcr_options() const noexcept {
    return (cfg_.auto_bus_off_recovery ? bxcan::MCR_ABOM : 0u) | (cfg_.auto_wakeup ? bxcan::MCR_AWUM : 0u) |
           (cfg_.no_auto_retransmit ? bxcan::MCR_NART : 0u) | (cfg_.tx_fifo_order ? bxcan::MCR_TXFP : 0u) |
           (cfg_.rx_fifo_locked ? bxcan::MCR_RFLM : 0u) | (cfg_.debug_freeze ? bxcan::MCR_DBF : 0u);
  }

  // Poll MSR until (MSR & mask) == want, at most mode_timeout_polls reads.
  [[nodiscard]] bool wait_msr(std::uint32_t mask, std::uint32_t want) noexcept {
    for (std::uint32_t i = 0; i < cfg_.mode_timeout_polls; ++i) {
      if ((io_.read(bxcan::MSR) & mask) == want) return true;
    }
    return false;
  }

  static std::uint32_t pack(const CanFrame& f, std::uint32_t first) noexcept {
    std::uint32_t v = 0;
    for (std::uint32_t i = 0; i < 4; ++i) v |= static_cast<std::uint32_t>(f.data[first + i]) << (8u * i);
    return v;
  }

  // Acknowledge completed mailboxes (RQCP, write 1 to clear, which also clears TXOK,
  // ALST, TERR) and count failed ones. Returns TSR as read.
  std::uint32_t service_tx() noexcept {
    const std::uint32_t tsr = io_.read(bxcan::TSR);
    std::uint32_t ack = 0;
    for (std::uint32_t m = 0; m < mailboxes; ++m) {
      const std::uint32_t s = tsr >> bxcan::tsr_shift(m);
      if ((s & bxcan::TSR_RQCP0) == 0u) continue;
      ack |= bxcan::TSR_RQCP0 << bxcan::tsr_shift(m);
      if ((s & bxcan::TSR_TXOK0) == 0u && (s & (bxcan::TSR_TERR0 | bxcan::TSR_ALST0)) != 0u) ++counters_.tx_errors;
    }
    if (ack != 0u) io_.write(bxcan::TSR, ack);
    return tsr;
  }

  // Sample ESR: count a new last-error code (then mark it consumed by writing LEC = 7)
  // and bus-off transitions. Returns true when bus-off.
  bool sample_errors() noexcept {
    const std::uint32_t esr = io_.read(bxcan::ESR);
    const auto lec = static_cast<bxcan::Lec>((esr & bxcan::ESR_LEC) >> bxcan::ESR_LEC_shift);
    if (lec != bxcan::Lec::none && lec != bxcan::Lec::software) {
      ++counters_.error_frames;
      if (lec == bxcan::Lec::ack || lec == bxcan::Lec::bit_recessive || lec == bxcan::Lec::bit_dominant) {
        ++counters_.tx_errors;
      } else {
        ++counters_.rx_errors;
      }
      io_.write(bxcan::ESR, static_cast<std::uint32_t>(bxcan::Lec::software) << bxcan::ESR_LEC_shift);
    }
    const bool boff = (esr & bxcan::ESR_BOFF) != 0u;
    if (boff && !was_bus_off_) ++counters_.bus_off_events;
    was_bus_off_ = boff;
    return boff;
  }

  void write_filters(std::span<const CanFilter> filters) noexcept {
    const std::uint32_t banks = cfg_.filter_banks;
    const std::uint32_t own = banks >= 32 ? 0xFFFFFFFFu : (1u << banks) - 1u;  // CAN1's banks
    io_.write(bxcan::FMR, (io_.read(bxcan::FMR) & ~bxcan::FMR_CAN2SB) | (banks << bxcan::FMR_CAN2SB_shift) |
                              bxcan::FMR_FINIT);
    io_.write(bxcan::FA1R, io_.read(bxcan::FA1R) & ~own);  // banks are writable only inactive
    std::uint32_t used = 0;
    std::uint32_t fifo1 = 0;
    const std::size_t n = filters.empty() ? 1u : filters.size();
    for (std::size_t i = 0; i < n; ++i) {
      const FilterBankValue v = filters.empty() ? FilterBankValue{0u, 0u} : filter_bank_value(filters[i]);
      const auto b = static_cast<std::uint32_t>(i);
      io_.write(bxcan::bank_fr1(b), v.fr1);
      io_.write(bxcan::bank_fr2(b), v.fr2);
      used |= 1u << b;
      if (!filters.empty() && (b & 1u) != 0u) fifo1 |= 1u << b;
    }
    io_.write(bxcan::FM1R, io_.read(bxcan::FM1R) & ~own);           // mask mode
    io_.write(bxcan::FS1R, io_.read(bxcan::FS1R) | used);           // 32-bit scale
    io_.write(bxcan::FFA1R, (io_.read(bxcan::FFA1R) & ~own) | fifo1);
    io_.write(bxcan::FA1R, (io_.read(bxcan::FA1R) & ~own) | used);
    io_.write(bxcan::FMR, io_.read(bxcan::FMR) & ~bxcan::FMR_FINIT);
    n_filters_ = filters.size();
  }

  Io& io_;
  BxCanConfig cfg_{};
  CanCounters counters_{};
  std::size_t n_filters_{0};
  std::uint32_t next_fifo_{0};
  bool started_{false};
  bool was_bus_off_{false};
};

// Compile-time check of the documented values (the unit test recomputes them by hand).
static_assert(bit_timing(42'000'000, 500'000) == BitTiming{6, 11, 2, 2}, "500 kbit/s at 42 MHz");
static_assert(bit_timing(42'000'000, 1'000'000) == BitTiming{3, 11, 2, 2}, "1 Mbit/s at 42 MHz");
static_assert(btr_value(bit_timing(42'000'000, 500'000)) == 0x011A0005u, "BTR 500 kbit/s");
static_assert(btr_value(bit_timing(42'000'000, 1'000'000)) == 0x011A0002u, "BTR 1 Mbit/s");

/// The CAN1 driver of the STM32F405/407 image (instantiated in bxcan.cpp).
using Can1 = BxCan<Mmio>;
extern template class BxCan<Mmio>;

}  // namespace hal::stm32f4
