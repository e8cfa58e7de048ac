// A small behavioural model of the bxCAN register block (RM0090 §32), written from the
// reference manual independently of the driver, for host tests of
// hal::stm32f4::BxCan<BxCanModel>. It implements the Io interface (read/write at byte
// offsets) and models what the driver relies on:
//  - MCR.INRQ/SLEEP -> MSR.INAK/SLAK, optionally after a delay or never (timeouts);
//  - TSR: TME per mailbox, RQCP/TXOK/ALST/TERR, write-1-to-clear via RQCP;
//  - TIR.TXRQ starts a transmission (recorded as a frame), a test completes it;
//  - RX FIFOs of depth 3 with FMP, FULL, FOVR (write 1 to clear), RFOM release, RFLM;
//  - acceptance filtering of bus frames with the bank registers (32-bit scale, mask
//    and list modes, lowest bank wins, FFA1R picks the FIFO, CAN2SB splits the banks);
//  - access rules: BTR only in init mode, FM1R/FS1R/FFA1R only with FINIT, bank
//    registers only with FINIT or the bank inactive, no TXRQ on a busy mailbox. A
//    violation is recorded, never silently accepted.
// Every access is logged so tests can check sequences.
#pragma once

#include <array>
#include <cstdint>
#include <deque>
#include <string>
#include <vector>

#include "hal/can_frame.hpp"
#include "hal/stm32f4/bxcan_regs.hpp"

namespace model {

namespace r = hal::stm32f4::bxcan;

struct Access {
  bool write;
  std::uint32_t offset;
  std::uint32_t value;
};

class BxCanModel {
 public:
  // ---- knobs
  std::uint32_t inak_delay_reads = 0;  ///< MSR reads before INAK follows INRQ
  bool never_enters_init = false;      ///< INAK never sets (e.g. clock not enabled)
  bool never_leaves_init = false;      ///< INAK never clears (no 11 recessive bits)

  // ---- observations
  std::vector<Access> log;
  std::vector<std::string> violations;
  std::vector<hal::CanFrame> transmitted;
  std::vector<std::uint32_t> transmitted_mailbox;
  std::uint32_t msr_reads = 0;

  // ---- registers with plain storage
  std::uint32_t mcr = r::MCR_reset_value;
  std::uint32_t btr = 0x01230000u;  // reset value
  std::uint32_t ier = 0;
  std::uint32_t esr = 0;
  std::uint32_t fmr = 0x2A1C0E01u;  // reset: CAN2SB = 14, FINIT = 1
  std::uint32_t fm1r = 0, fs1r = 0, ffa1r = 0, fa1r = 0;
  std::array<std::array<std::uint32_t, 2>, 28> bank{};

  [[nodiscard]] bool in_init() const { return (msr_ & r::MSR_INAK) != 0u; }

  std::uint32_t read(std::uint32_t off) noexcept {
    const std::uint32_t v = read_impl(off);
    log.push_back({false, off, v});
    return v;
  }

  void write(std::uint32_t off, std::uint32_t v) noexcept {
    log.push_back({true, off, v});
    write_impl(off, v);
  }

  // ---- test-side actions
  /// Finish the pending transmission of mailbox m.
  void complete_tx(std::uint32_t m, bool ok, bool arbitration_lost = false) {
    if (!tx_[m].pending) {
      violations.push_back("complete_tx on an idle mailbox");
      return;
    }
    tx_[m].pending = false;
    tx_[m].tir &= ~r::IR_TXRQ;
    std::uint32_t s = r::TSR_RQCP0;
    if (ok) s |= r::TSR_TXOK0;
    else if (arbitration_lost) s |= r::TSR_ALST0;
    else s |= r::TSR_TERR0;
    tx_status_[m] = s;
  }

  /// A frame on the bus: filtered like the hardware does. Returns the FIFO it went to
  /// (0 or 1) or -1 when no filter accepted it (or the controller is not running).
  int bus_frame(const hal::CanFrame& f) {
    if (in_init() || (mcr & r::MCR_SLEEP) != 0u) return -1;
    const std::uint32_t rir = (f.extended ? (f.id << r::IR_EXID_shift) | r::IR_IDE : f.id << r::IR_STID_shift) |
                              (f.remote ? r::IR_RTR : 0u);
    const std::uint32_t can2sb = (fmr & r::FMR_CAN2SB) >> r::FMR_CAN2SB_shift;
    if ((fmr & r::FMR_FINIT) != 0u) return -1;  // reception deactivated in filter init mode
    for (std::uint32_t b = 0; b < can2sb && b < 28; ++b) {
      if ((fa1r & (1u << b)) == 0u) continue;
      if ((fs1r & (1u << b)) == 0u) {
        violations.push_back("16-bit scale bank active (not modelled)");
        continue;
      }
      const bool list = (fm1r & (1u << b)) != 0u;
      const bool hit = list ? ((rir ^ bank[b][0]) & ~1u) == 0u || ((rir ^ bank[b][1]) & ~1u) == 0u
                            : ((rir ^ bank[b][0]) & bank[b][1] & ~1u) == 0u;
      if (!hit) continue;
      const int fifo = (ffa1r & (1u << b)) != 0u ? 1 : 0;
      Rx e;
      e.rir = rir;
      e.rdtr = f.len | (fmi(b, fifo) << r::RDTR_FMI_shift);
      for (std::uint32_t i = 0; i < 4; ++i) {
        e.rdlr |= static_cast<std::uint32_t>(f.data[i]) << (8 * i);
        e.rdhr |= static_cast<std::uint32_t>(f.data[4 + i]) << (8 * i);
      }
      push(fifo, e);
      return fifo;
    }
    return -1;
  }

  [[nodiscard]] std::size_t fifo_size(int f) const { return fifo_[static_cast<std::size_t>(f)].size(); }
  [[nodiscard]] bool tx_pending(std::uint32_t m) const { return tx_[m].pending; }
  [[nodiscard]] std::uint32_t msr() const { return msr_; }
  [[nodiscard]] std::uint32_t tsr() const { return tsr_value(); }
  [[nodiscard]] std::uint32_t rfr(int f) const { return rfr_value(static_cast<std::uint32_t>(f)); }

  void set_esr(std::uint32_t tec, std::uint32_t rec, bool boff, bool epvf, std::uint32_t lec) {
    esr = (rec << r::ESR_REC_shift) | (tec << r::ESR_TEC_shift) | (lec << r::ESR_LEC_shift) |
          (boff ? r::ESR_BOFF : 0u) | (epvf ? r::ESR_EPVF : 0u) | (tec >= 96 || rec >= 96 ? r::ESR_EWGF : 0u);
  }

  /// Writes only, in order (the read-polling in between left out).
  [[nodiscard]] std::vector<Access> writes() const {
    std::vector<Access> w;
    for (const Access& a : log)
      if (a.write) w.push_back(a);
    return w;
  }

 private:
  struct Tx {
    std::uint32_t tir = 0, tdtr = 0, tdlr = 0, tdhr = 0;
    bool pending = false;
  };
  struct Rx {
    std::uint32_t rir = 0, rdtr = 0, rdlr = 0, rdhr = 0;
  };

  std::uint32_t fmi(std::uint32_t b, int fifo) const {
    std::uint32_t n = 0;
    for (std::uint32_t k = 0; k < b; ++k)
      if (((ffa1r >> k) & 1u) == static_cast<std::uint32_t>(fifo)) ++n;  // one number per 32-bit mask bank
    return n;
  }

  void push(int fifo, const Rx& e) {
    auto& q = fifo_[static_cast<std::size_t>(fifo)];
    if (q.size() == 3) {
      fovr_[static_cast<std::size_t>(fifo)] = true;
      if ((mcr & r::MCR_RFLM) == 0u) q.back() = e;  // not locked: newest overwrites the last
      return;
    }
    q.push_back(e);
    if (q.size() == 3) full_[static_cast<std::size_t>(fifo)] = true;
  }

  std::uint32_t tsr_value() const {
    std::uint32_t v = 0;
    int first_free = -1;
    for (std::uint32_t m = 0; m < 3; ++m) {
      v |= tx_status_[m] << r::tsr_shift(m);
      if (!tx_[m].pending) {
        v |= r::tsr_tme(m);
        if (first_free < 0) first_free = static_cast<int>(m);
      }
    }
    if (first_free >= 0) v |= static_cast<std::uint32_t>(first_free) << 24;  // CODE
    return v;
  }

  std::uint32_t rfr_value(std::uint32_t f) const {
    return static_cast<std::uint32_t>(fifo_[f].size() > 3 ? 3 : fifo_[f].size()) | (full_[f] ? r::RFR_FULL : 0u) |
           (fovr_[f] ? r::RFR_FOVR : 0u);
  }

  std::uint32_t read_impl(std::uint32_t off) {
    if (off == r::MCR) return mcr;
    if (off == r::MSR) {
      ++msr_reads;
      update_msr();
      return msr_;
    }
    if (off == r::TSR) return tsr_value();
    if (off == r::RF0R) return rfr_value(0);
    if (off == r::RF1R) return rfr_value(1);
    if (off == r::IER) return ier;
    if (off == r::ESR) return esr;
    if (off == r::BTR) return btr;
    if (off == r::FMR) return fmr;
    if (off == r::FM1R) return fm1r;
    if (off == r::FS1R) return fs1r;
    if (off == r::FFA1R) return ffa1r;
    if (off == r::FA1R) return fa1r;
    for (std::uint32_t m = 0; m < 3; ++m) {
      const std::uint32_t b = r::tx_mailbox(m);
      if (off == b + r::TIR) return tx_[m].tir;
      if (off == b + r::TDTR) return tx_[m].tdtr;
      if (off == b + r::TDLR) return tx_[m].tdlr;
      if (off == b + r::TDHR) return tx_[m].tdhr;
    }
    for (std::uint32_t f = 0; f < 2; ++f) {
      const std::uint32_t b = r::rx_fifo(f);
      if (off >= b && off < b + 16) {
        if (fifo_[f].empty()) {
          violations.push_back("read of an empty RX FIFO mailbox");
          return 0;
        }
        const Rx& e = fifo_[f].front();
        return off == b ? e.rir : off == b + 4 ? e.rdtr : off == b + 8 ? e.rdlr : e.rdhr;
      }
    }
    if (off >= r::BANK0 && off < r::block_size) {
      const std::uint32_t i = (off - r::BANK0) / 4;
      return bank[i / 2][i % 2];
    }
    violations.push_back("read of an unmodelled offset " + std::to_string(off));
    return 0;
  }

  void update_msr() {
    const bool want_init = (mcr & r::MCR_INRQ) != 0u;
    const bool want_sleep = (mcr & r::MCR_SLEEP) != 0u && !want_init;
    if (countdown_ > 0) {
      --countdown_;
      return;
    }
    bool inak = want_init;
    if (want_init && never_enters_init) inak = false;
    if (!want_init && never_leaves_init && in_init()) inak = true;
    msr_ = (msr_ & ~(r::MSR_INAK | r::MSR_SLAK)) | (inak ? r::MSR_INAK : 0u) | (want_sleep ? r::MSR_SLAK : 0u);
  }

  void write_impl(std::uint32_t off, std::uint32_t v) {
    if (off == r::MCR) {
      if ((v & r::MCR_RESET) != 0u) violations.push_back("MCR.RESET written");
      if ((v & r::MCR_TTCM) != 0u) violations.push_back("time-triggered mode enabled");
      const bool change = ((mcr ^ v) & (r::MCR_INRQ | r::MCR_SLEEP)) != 0u;
      mcr = v;
      if (change) countdown_ = inak_delay_reads;
      return;
    }
    if (off == r::MSR) {
      violations.push_back("MSR written");
      return;
    }
    if (off == r::TSR) {
      for (std::uint32_t m = 0; m < 3; ++m) {
        const std::uint32_t bits = v >> r::tsr_shift(m);
        if ((bits & r::TSR_ABRQ0) != 0u) violations.push_back("abort requested");
        if ((bits & r::TSR_RQCP0) != 0u) tx_status_[m] = 0;  // clears TXOK, ALST, TERR too
      }
      return;
    }
    if (off == r::RF0R || off == r::RF1R) {
      const std::uint32_t f = off == r::RF0R ? 0 : 1;
      if ((v & r::RFR_FOVR) != 0u) fovr_[f] = false;
      if ((v & r::RFR_FULL) != 0u) full_[f] = false;
      if ((v & r::RFR_RFOM) != 0u) {
        if (fifo_[f].empty()) violations.push_back("RFOM on an empty FIFO");
        else fifo_[f].pop_front();
        full_[f] = false;  // releasing makes room
      }
      return;
    }
    if (off == r::IER) {
      ier = v;
      return;
    }
    if (off == r::ESR) {
      esr = (esr & ~r::ESR_LEC) | (v & r::ESR_LEC);  // only LEC is writable
      return;
    }
    if (off == r::BTR) {
      if (!in_init()) violations.push_back("BTR written outside init mode");
      else btr = v;
      return;
    }
    if (off == r::FMR) {
      fmr = v;
      return;
    }
    if (off == r::FM1R || off == r::FS1R || off == r::FFA1R) {
      if ((fmr & r::FMR_FINIT) == 0u) violations.push_back("filter mode/scale/FIFO written without FINIT");
      (off == r::FM1R ? fm1r : off == r::FS1R ? fs1r : ffa1r) = v;
      return;
    }
    if (off == r::FA1R) {
      fa1r = v;
      return;
    }
    for (std::uint32_t m = 0; m < 3; ++m) {
      const std::uint32_t b = r::tx_mailbox(m);
      if (off < b || off >= b + 16) continue;
      if (tx_[m].pending) {
        violations.push_back("write to a pending TX mailbox");
        return;
      }
      if (off == b + r::TDTR) tx_[m].tdtr = v;
      if (off == b + r::TDLR) tx_[m].tdlr = v;
      if (off == b + r::TDHR) tx_[m].tdhr = v;
      if (off == b + r::TIR) {
        tx_[m].tir = v;
        if ((v & r::IR_TXRQ) != 0u) start_tx(m);
      }
      return;
    }
    if (off >= r::BANK0 && off < r::block_size) {
      const std::uint32_t i = (off - r::BANK0) / 4;
      const std::uint32_t b = i / 2;
      if ((fmr & r::FMR_FINIT) == 0u && (fa1r & (1u << b)) != 0u)
        violations.push_back("active filter bank written outside filter init mode");
      bank[b][i % 2] = v;
      return;
    }
    violations.push_back("write to an unmodelled offset " + std::to_string(off));
  }

  void start_tx(std::uint32_t m) {
    if (in_init()) violations.push_back("TXRQ in init mode");
    Tx& t = tx_[m];
    t.pending = true;
    tx_status_[m] = 0;  // hardware clears RQCP when TXRQ is set
    hal::CanFrame f;
    f.extended = (t.tir & r::IR_IDE) != 0u;
    f.remote = (t.tir & r::IR_RTR) != 0u;
    f.id = f.extended ? t.tir >> r::IR_EXID_shift : t.tir >> r::IR_STID_shift;
    f.len = static_cast<std::uint8_t>(t.tdtr & r::DTR_DLC);
    for (std::uint32_t i = 0; i < 4; ++i) {
      f.data[i] = static_cast<std::uint8_t>(t.tdlr >> (8 * i));
      f.data[4 + i] = static_cast<std::uint8_t>(t.tdhr >> (8 * i));
    }
    transmitted.push_back(f);
    transmitted_mailbox.push_back(m);
  }

  std::uint32_t msr_ = r::MSR_reset_value;
  std::uint32_t countdown_ = 0;
  std::array<Tx, 3> tx_{};
  std::array<std::uint32_t, 3> tx_status_{};
  std::array<std::deque<Rx>, 2> fifo_{};
  std::array<bool, 2> full_{};
  std::array<bool, 2> fovr_{};
};

}  // namespace model
