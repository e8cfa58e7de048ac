// A behavioural model of one STM32G4 FDCAN instance (RM0440 Rev 4, chapter 44) and its
// message RAM, written from the reference manual, for host tests of
// hal::stm32g4::FdCan<FdCanModel>. It implements the driver's Io (registers at byte
// offsets, message RAM by word) and models what the driver relies on:
//  - CCCR.INIT follows a write after `init_delay_reads` CCCR reads (or never); CCE is
//    writable only with INIT, and clearing INIT clears CCE;
//  - protected registers (NBTP, DBTP, TDCR, TXBC, RXGFC, XIDAM) take writes only with
//    CCE and INIT set, otherwise the write is ignored and recorded as a violation;
//  - TXBAR: the Tx buffer element is decoded from the message RAM into a frame; with the
//    bus "acked" the transmission completes at once, otherwise the buffer stays pending
//    (TXBRP) and the FIFO fills (TXFQS free level, put index, TFQF);
//  - reception: a bus frame is filtered like the hardware (standard / extended lists of
//    LSS / LSE elements from the RAM, range / dual / classic types, FIFO / reject
//    configuration, first match wins, RXGFC.ANFS/ANFE for the rest), stored as an Rx
//    FIFO element (RXFnS fill level, get/put index, full, lost in blocking mode), and
//    RXFnA releases the element at the get index;
//  - PSR: a read resets LEC and DLEC to 7; bus-off sets PSR.BO and CCCR.INIT, clearing
//    INIT starts the recovery that finish_recovery() completes.
// Accesses are logged; a violation is recorded, never silently accepted.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "hal/can_fd.hpp"
#include "hal/stm32g4/fdcan_regs.hpp"

namespace model {

namespace g = hal::stm32g4::fdcan;

struct FdAccess {
  bool write;
  bool ram;
  std::uint32_t where;  ///< byte offset (register) or word index (RAM)
  std::uint32_t value;
};

class FdCanModel {
 public:
  // ---- knobs
  std::uint32_t init_delay_reads = 0;  ///< CCCR reads before INIT shows a written value
  bool init_stuck = false;             ///< INIT never follows (kernel clock off)
  bool bus_acks = true;                ///< transmissions complete at once

  // ---- observations
  std::vector<FdAccess> log;
  std::vector<std::string> violations;
  std::vector<hal::CanFdFrame> transmitted;
  std::vector<bool> transmitted_remote;
  std::vector<std::uint32_t> transmitted_buffer;
  bool recovery_started = false;
  std::uint32_t psr_reads = 0;

  // ---- plain registers
  std::uint32_t nbtp = g::NBTP_reset_value;
  std::uint32_t dbtp = g::DBTP_reset_value;
  std::uint32_t tdcr = 0x00000000u;
  std::uint32_t txbc = 0, rxgfc = 0, xidam = 0x1FFFFFFFu, ie = 0, ir = 0, ecr = 0;
  std::uint32_t psr = g::PSR_reset_value;
  std::array<std::uint32_t, g::ram_words> ram{};

  FdCanModel() {
    for (auto& w : ram) w = 0xDEADBEEFu;  // the message RAM is not initialised at reset
  }

  [[nodiscard]] std::uint32_t cccr() const { return cccr_; }
  [[nodiscard]] bool in_init() const { return init_shown_; }

  // ---- Io
  std::uint32_t read(std::uint32_t off) {
    const std::uint32_t v = read_impl(off);
    log.push_back({false, false, off, v});
    return v;
  }
  void write(std::uint32_t off, std::uint32_t v) {
    log.push_back({true, false, off, v});
    write_impl(off, v);
  }
  std::uint32_t ram_read(std::uint32_t w) {
    if (w >= g::ram_words) {
      violations.push_back("RAM read out of range");
      return 0;
    }
    log.push_back({false, true, w, ram[w]});
    return ram[w];
  }
  void ram_write(std::uint32_t w, std::uint32_t v) {
    log.push_back({true, true, w, v});
    if (w >= g::ram_words) {
      violations.push_back("RAM write out of range");
      return;
    }
    ram[w] = v;
  }

  // ---- test-side actions
  /// A frame on the bus. Returns the FIFO it was stored in, -1 when rejected or the
  /// controller is in INIT, -2 when the FIFO was full (lost).
  int bus_frame(const hal::CanFdFrame& f, bool remote = false) {
    if (in_init()) return -1;
    const int fifo = filter(f);
    if (fifo < 0) return -1;
    auto& q = rx_[static_cast<std::size_t>(fifo)];
    if (q.fill == g::rx_fifo_depth) {
      ir |= g::ir_rfl(static_cast<std::uint32_t>(fifo));
      return -2;
    }
    const std::uint32_t base = g::rx_element(static_cast<std::uint32_t>(fifo), q.put);
    ram[base] = (f.extended ? (f.id & hal::CanFrame::ext_id_mask) | g::E0_XTD : f.id << g::E0_STD_shift) |
                (remote ? g::E0_RTR : 0u) | (f.esi ? g::E0_ESI : 0u);
    const std::uint32_t dlc = f.fd ? hal::fd_dlc(f.len) : f.len;
    ram[base + 1] = (dlc << g::E1_DLC_shift) | (f.fd ? g::E1_FDF : 0u) | (f.brs ? g::E1_BRS : 0u);
    for (std::uint32_t w = 0; w < 16; ++w) {
      std::uint32_t v = 0;
      for (std::uint32_t b = 0; b < 4; ++b) v |= static_cast<std::uint32_t>(f.data[4 * w + b]) << (8 * b);
      ram[base + 2 + w] = v;
    }
    q.put = (q.put + 1) % g::rx_fifo_depth;
    ++q.fill;
    return fifo;
  }

  /// Bus-off: PSR.BO, TEC past 255, and the controller sets INIT itself.
  void go_bus_off() {
    psr |= g::PSR_BO | g::PSR_EP | g::PSR_EW;
    ecr = 0xFFu;  // TEC saturates in the register
    cccr_ |= g::CCCR_INIT;
    init_target_ = true;
    init_shown_ = true;
    ir |= g::IR_BO;
  }
  /// The 129 x 11 recessive bits were seen: error active again.
  void finish_recovery() {
    psr &= ~(g::PSR_BO | g::PSR_EP | g::PSR_EW);
    ecr = 0;
    recovery_started = false;
  }
  /// Complete every pending transmission (bus came up).
  void complete_pending() {
    tx_get_ = tx_put();
    txbrp_ = 0;
  }
  void set_lec(std::uint32_t lec, std::uint32_t dlec = 7) {
    psr = (psr & ~(g::PSR_LEC_mask | (g::PSR_LEC_mask << g::PSR_DLEC_shift))) | lec | (dlec << g::PSR_DLEC_shift);
  }
  [[nodiscard]] std::uint32_t fill(int fifo) const { return rx_[static_cast<std::size_t>(fifo)].fill; }
  [[nodiscard]] std::uint32_t txbrp() const { return txbrp_; }

  /// Writes to registers only, in order.
  [[nodiscard]] std::vector<FdAccess> reg_writes() const {
    std::vector<FdAccess> w;
    for (const FdAccess& a : log)
      if (a.write && !a.ram) w.push_back(a);
    return w;
  }

 private:
  struct RxFifo {
    std::uint32_t fill = 0, get = 0, put = 0;
  };

  [[nodiscard]] bool config_allowed() const { return init_shown_ && (cccr_ & g::CCCR_CCE) != 0u; }

  std::uint32_t tx_free() const {
    std::uint32_t n = 0;
    for (std::uint32_t b = 0; b < g::tx_buffers; ++b)
      if ((txbrp_ & (1u << b)) == 0u) ++n;
    return n;
  }
  std::uint32_t tx_put() const {
    // FIFO mode: the put index follows the get index (oldest pending) + pending count.
    std::uint32_t pending = g::tx_buffers - tx_free();
    return (tx_get_ + pending) % g::tx_buffers;
  }

  std::uint32_t read_impl(std::uint32_t off) {
    switch (off) {
      case g::CCCR:
        if (!init_stuck && init_shown_ != init_target_) {
          if (init_countdown_ == 0) {
            init_shown_ = init_target_;
          } else {
            --init_countdown_;
          }
        }
        return (cccr_ & ~g::CCCR_INIT) | (init_shown_ ? g::CCCR_INIT : 0u);
      case g::NBTP: return nbtp;
      case g::DBTP: return dbtp;
      case g::TDCR: return tdcr;
      case g::TXBC: return txbc;
      case g::RXGFC: return rxgfc;
      case g::XIDAM: return xidam;
      case g::IE: return ie;
      case g::IR: return ir;
      case g::ECR: return ecr;
      case g::ENDN: return 0x87654321u;
      case g::PSR: {
        ++psr_reads;
        const std::uint32_t v = psr;
        psr |= g::PSR_LEC_mask | (g::PSR_LEC_mask << g::PSR_DLEC_shift);  // reset to 7 on read
        return v;
      }
      case g::RXF0S:
      case g::RXF1S: {
        const auto& q = rx_[off == g::RXF0S ? 0 : 1];
        const std::uint32_t lost = ir & g::ir_rfl(off == g::RXF0S ? 0u : 1u);
        return q.fill | (q.get << g::RXFS_FGI_shift) | (q.put << g::RXFS_FPI_shift) |
               (q.fill == g::rx_fifo_depth ? g::RXFS_FF : 0u) | (lost != 0u ? g::RXFS_RFL : 0u);
      }
      case g::TXFQS: {
        const std::uint32_t free = tx_free();
        return free | (tx_get_ << g::TXFQS_TFGI_shift) | (tx_put() << g::TXFQS_TFQPI_shift) | (free == 0 ? g::TXFQS_TFQF : 0u);
      }
      case g::TXBRP: return txbrp_;
      default:
        violations.push_back("read of an unmodelled register " + std::to_string(off));
        return 0;
    }
  }

  void write_impl(std::uint32_t off, std::uint32_t v) {
    switch (off) {
      case g::CCCR: {
        const bool want_init = (v & g::CCCR_INIT) != 0u;
        if (!want_init && init_shown_ && (psr & g::PSR_BO) != 0u) recovery_started = true;
        std::uint32_t next = v;
        // Configuration bits (FDOE, BRSE, DAR, TXP, PXHD, ...) are protected.
        const std::uint32_t protected_bits = ~(g::CCCR_INIT | g::CCCR_CCE);
        if (((next ^ cccr_) & protected_bits) != 0u && !config_allowed()) {
          violations.push_back("CCCR configuration bits changed without CCE");
          next = (next & ~protected_bits) | (cccr_ & protected_bits);
        }
        if ((next & g::CCCR_CCE) != 0u && !init_shown_) {
          violations.push_back("CCE set while INIT does not read 1");
          next &= ~g::CCCR_CCE;
        }
        if (!want_init) next &= ~g::CCCR_CCE;  // the hardware clears CCE with INIT
        cccr_ = next;
        if (want_init != init_target_) {
          init_target_ = want_init;
          init_countdown_ = init_delay_reads;
          if (init_delay_reads == 0 && !init_stuck) init_shown_ = want_init;
        }
        return;
      }
      case g::NBTP: protected_write(nbtp, v, "NBTP"); return;
      case g::DBTP: protected_write(dbtp, v, "DBTP"); return;
      case g::TDCR: protected_write(tdcr, v, "TDCR"); return;
      case g::TXBC: protected_write(txbc, v, "TXBC"); return;
      case g::RXGFC: protected_write(rxgfc, v, "RXGFC"); return;
      case g::XIDAM: protected_write(xidam, v, "XIDAM"); return;
      case g::IE: ie = v; return;
      case g::IR: ir &= ~v; return;  // write 1 to clear
      case g::RXF0A:
      case g::RXF1A: {
        auto& q = rx_[off == g::RXF0A ? 0 : 1];
        if (q.fill == 0 || v != q.get) {
          violations.push_back("RXFnA acknowledges an index that is not the get index");
          return;
        }
        q.get = (q.get + 1) % g::rx_fifo_depth;
        --q.fill;
        return;
      }
      case g::TXBAR: {
        if (in_init()) {
          violations.push_back("TXBAR while in INIT");
          return;
        }
        for (std::uint32_t b = 0; b < g::tx_buffers; ++b) {
          if ((v & (1u << b)) == 0u) continue;
          if (b != tx_put() || tx_free() == 0) violations.push_back("TXBAR on a buffer that is not the FIFO put index");
          transmit(b);
        }
        return;
      }
      default:
        violations.push_back("write to an unmodelled register " + std::to_string(off));
    }
  }

  void protected_write(std::uint32_t& reg, std::uint32_t v, const char* name) {
    if (!config_allowed()) {
      violations.push_back(std::string(name) + " written without CCE and INIT");
      return;
    }
    reg = v;
  }

  void transmit(std::uint32_t b) {
    const std::uint32_t base = g::tx_element(b);
    const std::uint32_t t0 = ram[base], t1 = ram[base + 1];
    hal::CanFdFrame f{};
    f.extended = (t0 & g::E0_XTD) != 0u;
    f.id = f.extended ? t0 & hal::CanFrame::ext_id_mask : (t0 >> g::E0_STD_shift) & hal::CanFrame::std_id_mask;
    f.fd = (t1 & g::E1_FDF) != 0u;
    f.brs = (t1 & g::E1_BRS) != 0u;
    if (f.fd && (cccr_ & g::CCCR_FDOE) == 0u) violations.push_back("FD frame with FDOE off");
    if (f.brs && (cccr_ & g::CCCR_BRSE) == 0u) violations.push_back("BRS frame with BRSE off");
    f.len = hal::fd_len(static_cast<std::uint8_t>((t1 >> g::E1_DLC_shift) & 0xFu), f.fd);
    for (std::uint32_t i = 0; i < f.len; ++i) f.data[i] = static_cast<std::uint8_t>(ram[base + 2 + i / 4] >> (8 * (i % 4)));
    transmitted.push_back(f);
    transmitted_remote.push_back((t0 & g::E0_RTR) != 0u);
    transmitted_buffer.push_back(b);
    if (!bus_acks) {
      txbrp_ |= 1u << b;
    } else {
      tx_get_ = (b + 1) % g::tx_buffers;
    }
  }

  // RM0440 §44.3.4 acceptance filtering: first matching enabled element of the list for
  // the frame's format; the global filter for frames that match none.
  int filter(const hal::CanFdFrame& f) const {
    const bool ext = f.extended;
    const std::uint32_t n = ext ? (rxgfc >> g::RXGFC_LSE_shift) & 0xFu : (rxgfc >> g::RXGFC_LSS_shift) & 0x1Fu;
    const std::uint32_t id = ext ? (f.id & xidam) : f.id;
    for (std::uint32_t i = 0; i < n; ++i) {
      std::uint32_t type, config, id1, id2;
      if (ext) {
        const std::uint32_t w0 = ram[g::ram_flesa + 2 * i], w1 = ram[g::ram_flesa + 2 * i + 1];
        config = w0 >> g::EF0_EFEC_shift;
        id1 = w0 & 0x1FFFFFFFu;
        type = w1 >> g::EF1_EFT_shift;
        id2 = w1 & 0x1FFFFFFFu;
      } else {
        const std::uint32_t w = ram[g::ram_flssa + i];
        type = w >> g::SF_SFT_shift;
        config = (w >> g::SF_SFEC_shift) & 0x7u;
        id1 = (w >> g::SF_SFID1_shift) & 0x7FFu;
        id2 = (w >> g::SF_SFID2_shift) & 0x7FFu;
        if (type == 3) continue;  // disabled
      }
      if (config == 0) continue;  // element disabled
      bool hit = false;
      switch (type) {
        case 0: hit = id >= id1 && id <= id2; break;
        case 1: hit = id == id1 || id == id2; break;
        case 2: hit = (id & id2) == (id1 & id2); break;
        default: break;
      }
      if (!hit) continue;
      if (config == 1) return 0;
      if (config == 2) return 1;
      if (config == 3) return -1;
      return -1;  // priority configurations are not used by the driver
    }
    const std::uint32_t anf = (rxgfc >> (ext ? g::RXGFC_ANFE_shift : g::RXGFC_ANFS_shift)) & 0x3u;
    return anf == 0 ? 0 : anf == 1 ? 1 : -1;
  }

  std::uint32_t cccr_ = g::CCCR_reset_value;
  bool init_target_ = true, init_shown_ = true;
  std::uint32_t init_countdown_ = 0;
  std::array<RxFifo, 2> rx_{};
  std::uint32_t txbrp_ = 0, tx_get_ = 0;
};

}  // namespace model
