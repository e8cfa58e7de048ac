// FDCAN register map and message RAM layout of the STM32G4 (RM0440 Rev 4, chapter 44
// "FD controller area network (FDCAN)"). This header and fdcan.hpp are the only places
// with FDCAN register knowledge.
//
// References, by section of RM0440 Rev 4:
//  - §44.3.3 Message RAM: on the G4 the layout is fixed (no start-address registers as on
//    other M_CAN parts): per instance 212 words (0x350 bytes) at SRAMCAN_BASE +
//    instance x 0x400: 28 standard filters (1 word), 8 extended filters (2 words),
//    Rx FIFO 0 and Rx FIFO 1 (3 elements x 18 words), Tx event FIFO (3 x 2 words),
//    Tx buffers (3 x 18 words). Elements are 18 words whatever the payload: 2 header
//    words + 64 data bytes.
//  - §44.3.6-44.3.9 the element formats (Rx FIFO element, Tx buffer element, Tx event
//    element, standard and extended filter elements; the standard filter element is
//    Tables 402/403).
//  - §44.4 the registers (offsets from the instance base, FDCAN1 at 0x40006400).
//
// As for bxCAN, the driver goes through an `Io` object; here it has two address spaces:
//   std::uint32_t read(std::uint32_t offset) noexcept;            // register, byte offset
//   void write(std::uint32_t offset, std::uint32_t value) noexcept;
//   std::uint32_t ram_read(std::uint32_t word) noexcept;          // message RAM, word index
//   void ram_write(std::uint32_t word, std::uint32_t value) noexcept;
// `Mmio` maps them to volatile 32-bit accesses; host tests use a model (tests/unit/hal).
#pragma once

#include <cstdint>

namespace hal::stm32g4 {

namespace fdcan {

// ---------------------------------------------------------------- bases (RM0440 §2.2.2)
inline constexpr std::uintptr_t FDCAN1_BASE = 0x40006400u;
inline constexpr std::uintptr_t FDCAN2_BASE = 0x40006800u;
inline constexpr std::uintptr_t FDCAN3_BASE = 0x40006C00u;
inline constexpr std::uintptr_t SRAMCAN_BASE = 0x4000A400u;  ///< FDCAN1's message RAM
inline constexpr std::uintptr_t SRAMCAN_STRIDE = 0x400u;     ///< next instance's RAM

// ---------------------------------------------------------------- registers (§44.4)
inline constexpr std::uint32_t CREL = 0x000;   ///< core release
inline constexpr std::uint32_t ENDN = 0x004;   ///< endian test value 0x87654321
inline constexpr std::uint32_t DBTP = 0x00C;   ///< data bit timing (protected)
inline constexpr std::uint32_t TEST = 0x010;
inline constexpr std::uint32_t RWD = 0x014;
inline constexpr std::uint32_t CCCR = 0x018;   ///< CC control
inline constexpr std::uint32_t NBTP = 0x01C;   ///< nominal bit timing (protected)
inline constexpr std::uint32_t TSCC = 0x020;
inline constexpr std::uint32_t TSCV = 0x024;
inline constexpr std::uint32_t TOCC = 0x028;
inline constexpr std::uint32_t TOCV = 0x02C;
inline constexpr std::uint32_t ECR = 0x040;    ///< error counters
inline constexpr std::uint32_t PSR = 0x044;    ///< protocol status (reading resets LEC/DLEC)
inline constexpr std::uint32_t TDCR = 0x048;   ///< transmitter delay compensation (protected)
inline constexpr std::uint32_t IR = 0x050;     ///< interrupt flags (write 1 to clear)
inline constexpr std::uint32_t IE = 0x054;
inline constexpr std::uint32_t ILS = 0x058;
inline constexpr std::uint32_t ILE = 0x05C;
inline constexpr std::uint32_t RXGFC = 0x080;  ///< global filter configuration (protected)
inline constexpr std::uint32_t XIDAM = 0x084;  ///< extended ID AND mask (protected)
inline constexpr std::uint32_t HPMS = 0x088;
inline constexpr std::uint32_t RXF0S = 0x090;  ///< Rx FIFO 0 status
inline constexpr std::uint32_t RXF0A = 0x094;  ///< Rx FIFO 0 acknowledge
inline constexpr std::uint32_t RXF1S = 0x098;
inline constexpr std::uint32_t RXF1A = 0x09C;
inline constexpr std::uint32_t TXBC = 0x0C0;   ///< Tx buffer configuration (protected)
inline constexpr std::uint32_t TXFQS = 0x0C4;  ///< Tx FIFO/queue status
inline constexpr std::uint32_t TXBRP = 0x0C8;  ///< Tx buffer request pending
inline constexpr std::uint32_t TXBAR = 0x0CC;  ///< Tx buffer add request
inline constexpr std::uint32_t TXBCR = 0x0D0;  ///< Tx buffer cancellation request
inline constexpr std::uint32_t TXBTO = 0x0D4;  ///< Tx buffer transmission occurred
inline constexpr std::uint32_t TXBCF = 0x0D8;  ///< Tx buffer cancellation finished
inline constexpr std::uint32_t TXEFS = 0x0E4;
inline constexpr std::uint32_t TXEFA = 0x0E8;
inline constexpr std::uint32_t CKDIV = 0x100;  ///< kernel clock divider (FDCAN1 block only, shared)

inline constexpr std::uint32_t rxfs(std::uint32_t fifo) noexcept { return fifo == 0 ? RXF0S : RXF1S; }
inline constexpr std::uint32_t rxfa(std::uint32_t fifo) noexcept { return fifo == 0 ? RXF0A : RXF1A; }

// CCCR (§44.4.7)
inline constexpr std::uint32_t CCCR_INIT = 1u << 0;
inline constexpr std::uint32_t CCCR_CCE = 1u << 1;
inline constexpr std::uint32_t CCCR_ASM = 1u << 2;
inline constexpr std::uint32_t CCCR_CSA = 1u << 3;
inline constexpr std::uint32_t CCCR_CSR = 1u << 4;
inline constexpr std::uint32_t CCCR_MON = 1u << 5;
inline constexpr std::uint32_t CCCR_DAR = 1u << 6;   ///< disable automatic retransmission
inline constexpr std::uint32_t CCCR_TEST = 1u << 7;
inline constexpr std::uint32_t CCCR_FDOE = 1u << 8;  ///< FD operation enable
inline constexpr std::uint32_t CCCR_BRSE = 1u << 9;  ///< bit-rate switching enable
inline constexpr std::uint32_t CCCR_PXHD = 1u << 12; ///< protocol exception handling disable
inline constexpr std::uint32_t CCCR_EFBI = 1u << 13;
inline constexpr std::uint32_t CCCR_TXP = 1u << 14;  ///< transmit pause
inline constexpr std::uint32_t CCCR_NISO = 1u << 15; ///< Bosch non-ISO CAN FD
inline constexpr std::uint32_t CCCR_reset_value = CCCR_INIT;

// NBTP (§44.4.8): fields hold value - 1.
inline constexpr std::uint32_t NBTP_NTSEG2_shift = 0;   // 7 bits
inline constexpr std::uint32_t NBTP_NTSEG1_shift = 8;   // 8 bits
inline constexpr std::uint32_t NBTP_NBRP_shift = 16;    // 9 bits
inline constexpr std::uint32_t NBTP_NSJW_shift = 25;    // 7 bits
inline constexpr std::uint32_t NBTP_reset_value = 0x06000A03u;
// DBTP (§44.4.3): fields hold value - 1.
inline constexpr std::uint32_t DBTP_DSJW_shift = 0;     // 4 bits
inline constexpr std::uint32_t DBTP_DTSEG2_shift = 4;   // 4 bits
inline constexpr std::uint32_t DBTP_DTSEG1_shift = 8;   // 5 bits
inline constexpr std::uint32_t DBTP_DBRP_shift = 16;    // 5 bits
inline constexpr std::uint32_t DBTP_TDC = 1u << 23;     ///< transceiver delay compensation
inline constexpr std::uint32_t DBTP_reset_value = 0x00000A33u;
// TDCR (§44.4.15)
inline constexpr std::uint32_t TDCR_TDCF_shift = 0;     // 7 bits, filter window
inline constexpr std::uint32_t TDCR_TDCO_shift = 8;     // 7 bits, offset (mtq)

// ECR (§44.4.13)
inline constexpr std::uint32_t ECR_TEC_mask = 0xFFu;
inline constexpr std::uint32_t ECR_REC_shift = 8;
inline constexpr std::uint32_t ECR_REC_mask = 0x7Fu;
inline constexpr std::uint32_t ECR_RP = 1u << 15;
// PSR (§44.4.14)
inline constexpr std::uint32_t PSR_LEC_mask = 0x7u;
inline constexpr std::uint32_t PSR_ACT_shift = 3;       // 2 bits: 00 sync, 01 idle, 10 rx, 11 tx
inline constexpr std::uint32_t PSR_EP = 1u << 5;
inline constexpr std::uint32_t PSR_EW = 1u << 6;
inline constexpr std::uint32_t PSR_BO = 1u << 7;
inline constexpr std::uint32_t PSR_DLEC_shift = 8;      // 3 bits
inline constexpr std::uint32_t PSR_PXE = 1u << 14;
inline constexpr std::uint32_t PSR_reset_value = 0x00000707u;
/// Last error code (PSR.LEC and PSR.DLEC); 7 = no change since the last read.
enum class Lec : std::uint8_t { none = 0, stuff = 1, form = 2, ack = 3, bit1 = 4, bit0 = 5, crc = 6, no_change = 7 };

// IR (§44.4.16, G4 bit positions)
inline constexpr std::uint32_t IR_RF0L = 1u << 2;
inline constexpr std::uint32_t IR_RF1L = 1u << 5;
inline constexpr std::uint32_t IR_BO = 1u << 19;
inline constexpr std::uint32_t ir_rfl(std::uint32_t fifo) noexcept { return fifo == 0 ? IR_RF0L : IR_RF1L; }

// RXGFC (§44.4.20)
inline constexpr std::uint32_t RXGFC_RRFE = 1u << 0;    ///< reject remote frames, extended
inline constexpr std::uint32_t RXGFC_RRFS = 1u << 1;    ///< reject remote frames, standard
inline constexpr std::uint32_t RXGFC_ANFE_shift = 2;    ///< non-matching extended: 0 FIFO0, 1 FIFO1, 2/3 reject
inline constexpr std::uint32_t RXGFC_ANFS_shift = 4;    ///< non-matching standard: same coding
inline constexpr std::uint32_t RXGFC_F1OM = 1u << 8;    ///< FIFO 1 overwrite mode
inline constexpr std::uint32_t RXGFC_F0OM = 1u << 9;
inline constexpr std::uint32_t RXGFC_LSS_shift = 16;    ///< standard filters in use, 0..28
inline constexpr std::uint32_t RXGFC_LSE_shift = 24;    ///< extended filters in use, 0..8
inline constexpr std::uint32_t ANF_fifo0 = 0, ANF_fifo1 = 1, ANF_reject = 2;

// RXFnS (§44.4.23/25)
inline constexpr std::uint32_t RXFS_FFL_mask = 0xFu;    ///< fill level 0..3
inline constexpr std::uint32_t RXFS_FGI_shift = 8;      ///< get index (2 bits)
inline constexpr std::uint32_t RXFS_FPI_shift = 16;     ///< put index (2 bits)
inline constexpr std::uint32_t RXFS_FF = 1u << 24;      ///< full
inline constexpr std::uint32_t RXFS_RFL = 1u << 25;     ///< message lost (copy of IR.RFnL)

// TXBC (§44.4.27) and TXFQS (§44.4.28)
inline constexpr std::uint32_t TXBC_TFQM = 1u << 24;    ///< 1 = queue (ID order), 0 = FIFO
inline constexpr std::uint32_t TXFQS_TFFL_mask = 0x7u;  ///< free FIFO elements 0..3
inline constexpr std::uint32_t TXFQS_TFGI_shift = 8;
inline constexpr std::uint32_t TXFQS_TFQPI_shift = 16;  ///< put index (2 bits)
inline constexpr std::uint32_t TXFQS_TFQF = 1u << 21;   ///< FIFO full

// ---------------------------------------------------------------- message RAM (§44.3.3)
inline constexpr std::uint32_t std_filters = 28;
inline constexpr std::uint32_t ext_filters = 8;
inline constexpr std::uint32_t rx_fifo_depth = 3;
inline constexpr std::uint32_t tx_buffers = 3;
inline constexpr std::uint32_t element_words = 18;       ///< Rx and Tx elements: 2 + 16 words
inline constexpr std::uint32_t ram_flssa = 0;             ///< word index of standard filter 0
inline constexpr std::uint32_t ram_flesa = ram_flssa + std_filters;           // 28  (byte 0x070)
inline constexpr std::uint32_t ram_f0sa = ram_flesa + 2u * ext_filters;       // 44  (byte 0x0B0)
inline constexpr std::uint32_t ram_f1sa = ram_f0sa + rx_fifo_depth * element_words;  // 98  (0x188)
inline constexpr std::uint32_t ram_efsa = ram_f1sa + rx_fifo_depth * element_words;  // 152 (0x260)
inline constexpr std::uint32_t ram_tbsa = ram_efsa + 2u * 3u;                 // 158 (byte 0x278)
inline constexpr std::uint32_t ram_words = ram_tbsa + tx_buffers * element_words;    // 212 (0x350)
static_assert(ram_flesa * 4 == 0x070 && ram_f0sa * 4 == 0x0B0 && ram_f1sa * 4 == 0x188 && ram_efsa * 4 == 0x260 &&
              ram_tbsa * 4 == 0x278 && ram_words * 4 == 0x350, "RM0440 §44.3.3 message RAM layout");

inline constexpr std::uint32_t rx_element(std::uint32_t fifo, std::uint32_t i) noexcept {
  return (fifo == 0 ? ram_f0sa : ram_f1sa) + i * element_words;
}
inline constexpr std::uint32_t tx_element(std::uint32_t i) noexcept { return ram_tbsa + i * element_words; }

// Rx/Tx element header words (§44.3.6, §44.3.7)
inline constexpr std::uint32_t E0_ID_mask = 0x1FFFFFFFu;  ///< 29-bit ID; a standard ID in bits 28:18
inline constexpr std::uint32_t E0_STD_shift = 18;
inline constexpr std::uint32_t E0_RTR = 1u << 29;
inline constexpr std::uint32_t E0_XTD = 1u << 30;
inline constexpr std::uint32_t E0_ESI = 1u << 31;
inline constexpr std::uint32_t E1_DLC_shift = 16;         // 4 bits
inline constexpr std::uint32_t E1_BRS = 1u << 20;
inline constexpr std::uint32_t E1_FDF = 1u << 21;
inline constexpr std::uint32_t E1_EFC = 1u << 23;         ///< Tx: store a Tx event
inline constexpr std::uint32_t E1_MM_shift = 24;          ///< Tx: message marker
inline constexpr std::uint32_t R1_FIDX_shift = 24;        ///< Rx: filter index (7 bits)
inline constexpr std::uint32_t R1_ANMF = 1u << 31;        ///< Rx: accepted without a filter match

// Standard filter element (§44.3.8, Tables 402/403): one word.
inline constexpr std::uint32_t SF_SFT_shift = 30;    ///< 0 range, 1 dual, 2 classic (id/mask), 3 disabled
inline constexpr std::uint32_t SF_SFEC_shift = 27;   ///< 0 disable, 1 FIFO0, 2 FIFO1, 3 reject, ...
inline constexpr std::uint32_t SF_SFID1_shift = 16;  // 11 bits
inline constexpr std::uint32_t SF_SFID2_shift = 0;   // 11 bits
// Extended filter element (§44.3.9): two words.
inline constexpr std::uint32_t EF0_EFEC_shift = 29;  ///< word 0: config (same coding as SFEC), EFID1 28:0
inline constexpr std::uint32_t EF1_EFT_shift = 30;   ///< word 1: 0 range, 1 dual, 2 classic; EFID2 28:0
inline constexpr std::uint32_t FT_classic = 2;
inline constexpr std::uint32_t FEC_fifo0 = 1, FEC_fifo1 = 2;

}  // namespace fdcan

/// Register and message-RAM access by volatile 32-bit loads and stores.
class Mmio {
 public:
  constexpr Mmio(std::uintptr_t base, std::uintptr_t ram_base) noexcept : base_(base), ram_(ram_base) {}
  [[nodiscard]] std::uint32_t read(std::uint32_t offset) const noexcept { return *at(base_ + offset); }
  void write(std::uint32_t offset, std::uint32_t value) const noexcept { *at(base_ + offset) = value; }
  [[nodiscard]] std::uint32_t ram_read(std::uint32_t word) const noexcept { return *at(ram_ + std::uintptr_t{4} * word); }
  void ram_write(std::uint32_t word, std::uint32_t value) const noexcept { *at(ram_ + std::uintptr_t{4} * word) = value; }

 private:
  [[nodiscard]] static volatile std::uint32_t* at(std::uintptr_t a) noexcept {
    // Deviation (intentional): integer-to-pointer cast is how MMIO is reached.
    return reinterpret_cast<volatile std::uint32_t*>(a);
  }
  std::uintptr_t base_;
  std::uintptr_t ram_;
};

}  // namespace hal::stm32g4
