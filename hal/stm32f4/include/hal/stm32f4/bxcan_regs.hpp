// bxCAN register map of the STM32F405/407 (RM0090 rev 19, §32.9), CAN1 at 0x40006400.
// This header and bxcan.hpp are the only places with bxCAN register knowledge.
//
// The driver does not touch memory directly: it goes through an `Io` object with
//   std::uint32_t read(std::uint32_t offset) noexcept;
//   void write(std::uint32_t offset, std::uint32_t value) noexcept;
// where `offset` is a byte offset from the controller base (the constants below, taken
// from the register struct with offsetof). On the MCU, `Mmio` turns these into volatile
// 32-bit accesses; on the host, a register model reacts to writes like the silicon does
// (INRQ -> INAK, RFOM -> next FIFO entry, write-1-to-clear flags), so the register
// sequences are tested without hardware.
#pragma once

#include <cstddef>
#include <cstdint>

namespace hal::stm32f4 {

struct BxCanTxMailbox {
  volatile std::uint32_t TIR;   ///< identifier, RTR, IDE, TXRQ
  volatile std::uint32_t TDTR;  ///< DLC, TGT, time stamp
  volatile std::uint32_t TDLR;  ///< data bytes 0..3 (byte 0 in bits 7:0)
  volatile std::uint32_t TDHR;  ///< data bytes 4..7
};

struct BxCanRxMailbox {
  volatile std::uint32_t RIR;
  volatile std::uint32_t RDTR;  ///< DLC, filter match index, time stamp
  volatile std::uint32_t RDLR;
  volatile std::uint32_t RDHR;
};

struct BxCanFilterBank {
  volatile std::uint32_t FR1;  ///< 32-bit mask mode: identifier
  volatile std::uint32_t FR2;  ///< 32-bit mask mode: mask (1 = must match)
};

/// The register block, laid out as in the reference manual.
struct BxCanRegisters {
  volatile std::uint32_t MCR;   // 0x000
  volatile std::uint32_t MSR;   // 0x004
  volatile std::uint32_t TSR;   // 0x008
  volatile std::uint32_t RF0R;  // 0x00C
  volatile std::uint32_t RF1R;  // 0x010
  volatile std::uint32_t IER;   // 0x014
  volatile std::uint32_t ESR;   // 0x018
  volatile std::uint32_t BTR;   // 0x01C
  std::uint32_t reserved0[88];  // 0x020..0x17F
  BxCanTxMailbox tx[3];         // 0x180
  BxCanRxMailbox rx[2];         // 0x1B0
  std::uint32_t reserved1[12];  // 0x1D0..0x1FF
  volatile std::uint32_t FMR;   // 0x200
  volatile std::uint32_t FM1R;  // 0x204
  std::uint32_t reserved2;
  volatile std::uint32_t FS1R;  // 0x20C
  std::uint32_t reserved3;
  volatile std::uint32_t FFA1R; // 0x214
  std::uint32_t reserved4;
  volatile std::uint32_t FA1R;  // 0x21C
  std::uint32_t reserved5[8];   // 0x220..0x23F
  BxCanFilterBank bank[28];     // 0x240..0x31F
};

namespace bxcan {

// ---------------------------------------------------------------- offsets
inline constexpr std::uint32_t MCR = offsetof(BxCanRegisters, MCR);
inline constexpr std::uint32_t MSR = offsetof(BxCanRegisters, MSR);
inline constexpr std::uint32_t TSR = offsetof(BxCanRegisters, TSR);
inline constexpr std::uint32_t RF0R = offsetof(BxCanRegisters, RF0R);
inline constexpr std::uint32_t RF1R = offsetof(BxCanRegisters, RF1R);
inline constexpr std::uint32_t IER = offsetof(BxCanRegisters, IER);
inline constexpr std::uint32_t ESR = offsetof(BxCanRegisters, ESR);
inline constexpr std::uint32_t BTR = offsetof(BxCanRegisters, BTR);
inline constexpr std::uint32_t TX0 = offsetof(BxCanRegisters, tx);
inline constexpr std::uint32_t RX0 = offsetof(BxCanRegisters, rx);
inline constexpr std::uint32_t FMR = offsetof(BxCanRegisters, FMR);
inline constexpr std::uint32_t FM1R = offsetof(BxCanRegisters, FM1R);
inline constexpr std::uint32_t FS1R = offsetof(BxCanRegisters, FS1R);
inline constexpr std::uint32_t FFA1R = offsetof(BxCanRegisters, FFA1R);
inline constexpr std::uint32_t FA1R = offsetof(BxCanRegisters, FA1R);
inline constexpr std::uint32_t BANK0 = offsetof(BxCanRegisters, bank);
inline constexpr std::uint32_t block_size = sizeof(BxCanRegisters);

inline constexpr std::uint32_t tx_stride = sizeof(BxCanTxMailbox);
inline constexpr std::uint32_t rx_stride = sizeof(BxCanRxMailbox);
inline constexpr std::uint32_t bank_stride = sizeof(BxCanFilterBank);

/// Offsets inside the mailbox structs.
inline constexpr std::uint32_t TIR = 0x0, TDTR = 0x4, TDLR = 0x8, TDHR = 0xC;
inline constexpr std::uint32_t RIR = 0x0, RDTR = 0x4, RDLR = 0x8, RDHR = 0xC;

[[nodiscard]] constexpr std::uint32_t tx_mailbox(std::uint32_t m) noexcept { return TX0 + m * tx_stride; }
[[nodiscard]] constexpr std::uint32_t rx_fifo(std::uint32_t f) noexcept { return RX0 + f * rx_stride; }
[[nodiscard]] constexpr std::uint32_t rfr(std::uint32_t f) noexcept { return f == 0 ? RF0R : RF1R; }
[[nodiscard]] constexpr std::uint32_t bank_fr1(std::uint32_t b) noexcept { return BANK0 + b * bank_stride; }
[[nodiscard]] constexpr std::uint32_t bank_fr2(std::uint32_t b) noexcept { return bank_fr1(b) + 4u; }

static_assert(MSR == 0x004 && ESR == 0x018 && BTR == 0x01C, "bxCAN map: control registers");
static_assert(TX0 == 0x180 && tx_mailbox(2) == 0x1A0 && RX0 == 0x1B0 && rx_fifo(1) == 0x1C0, "bxCAN map: mailboxes");
static_assert(FMR == 0x200 && FS1R == 0x20C && FFA1R == 0x214 && FA1R == 0x21C, "bxCAN map: filter control");
static_assert(BANK0 == 0x240 && bank_fr2(27) == 0x31C && block_size == 0x320, "bxCAN map: filter banks");

// ---------------------------------------------------------------- bits
// MCR
inline constexpr std::uint32_t MCR_INRQ = 1u << 0;
inline constexpr std::uint32_t MCR_SLEEP = 1u << 1;
inline constexpr std::uint32_t MCR_TXFP = 1u << 2;
inline constexpr std::uint32_t MCR_RFLM = 1u << 3;
inline constexpr std::uint32_t MCR_NART = 1u << 4;
inline constexpr std::uint32_t MCR_AWUM = 1u << 5;
inline constexpr std::uint32_t MCR_ABOM = 1u << 6;
inline constexpr std::uint32_t MCR_TTCM = 1u << 7;
inline constexpr std::uint32_t MCR_RESET = 1u << 15;
inline constexpr std::uint32_t MCR_DBF = 1u << 16;
inline constexpr std::uint32_t MCR_reset_value = 0x00010002u;
// MSR
inline constexpr std::uint32_t MSR_INAK = 1u << 0;
inline constexpr std::uint32_t MSR_SLAK = 1u << 1;
inline constexpr std::uint32_t MSR_reset_value = 0x00000C02u;
// TSR: per mailbox m, status bits at 8*m; TME at 26+m
inline constexpr std::uint32_t TSR_RQCP0 = 1u << 0;
inline constexpr std::uint32_t TSR_TXOK0 = 1u << 1;
inline constexpr std::uint32_t TSR_ALST0 = 1u << 2;
inline constexpr std::uint32_t TSR_TERR0 = 1u << 3;
inline constexpr std::uint32_t TSR_ABRQ0 = 1u << 7;
inline constexpr std::uint32_t TSR_TME0 = 1u << 26;
[[nodiscard]] constexpr std::uint32_t tsr_shift(std::uint32_t m) noexcept { return 8u * m; }
[[nodiscard]] constexpr std::uint32_t tsr_tme(std::uint32_t m) noexcept { return TSR_TME0 << m; }
// RFxR
inline constexpr std::uint32_t RFR_FMP = 0x3u;
inline constexpr std::uint32_t RFR_FULL = 1u << 3;
inline constexpr std::uint32_t RFR_FOVR = 1u << 4;
inline constexpr std::uint32_t RFR_RFOM = 1u << 5;
// ESR
inline constexpr std::uint32_t ESR_EWGF = 1u << 0;
inline constexpr std::uint32_t ESR_EPVF = 1u << 1;
inline constexpr std::uint32_t ESR_BOFF = 1u << 2;
inline constexpr std::uint32_t ESR_LEC_shift = 4;
inline constexpr std::uint32_t ESR_LEC = 7u << ESR_LEC_shift;
inline constexpr std::uint32_t ESR_TEC_shift = 16;
inline constexpr std::uint32_t ESR_REC_shift = 24;
/// Last error codes (ESR.LEC).
enum class Lec : std::uint8_t { none = 0, stuff = 1, form = 2, ack = 3, bit_recessive = 4, bit_dominant = 5, crc = 6, software = 7 };
// BTR
inline constexpr std::uint32_t BTR_TS1_shift = 16;
inline constexpr std::uint32_t BTR_TS2_shift = 20;
inline constexpr std::uint32_t BTR_SJW_shift = 24;
inline constexpr std::uint32_t BTR_LBKM = 1u << 30;
inline constexpr std::uint32_t BTR_SILM = 1u << 31;
// TIR / RIR
inline constexpr std::uint32_t IR_TXRQ = 1u << 0;
inline constexpr std::uint32_t IR_RTR = 1u << 1;
inline constexpr std::uint32_t IR_IDE = 1u << 2;
inline constexpr std::uint32_t IR_EXID_shift = 3;
inline constexpr std::uint32_t IR_STID_shift = 21;
// TDTR / RDTR
inline constexpr std::uint32_t DTR_DLC = 0xFu;
inline constexpr std::uint32_t RDTR_FMI_shift = 8;
// FMR
inline constexpr std::uint32_t FMR_FINIT = 1u << 0;
inline constexpr std::uint32_t FMR_CAN2SB_shift = 8;
inline constexpr std::uint32_t FMR_CAN2SB = 0x3Fu << FMR_CAN2SB_shift;

inline constexpr std::uint32_t filter_bank_count = 28;  ///< shared by CAN1 and CAN2

/// CAN1 base on STM32F405/407 (APB1).
inline constexpr std::uintptr_t CAN1_BASE = 0x40006400u;

}  // namespace bxcan

/// Memory-mapped access for the real controller. Cost: one volatile load/store.
class Mmio {
 public:
  explicit constexpr Mmio(std::uintptr_t base) noexcept : base_(base) {}
  [[nodiscard]] std::uint32_t read(std::uint32_t offset) const noexcept { return *reg(offset); }
  void write(std::uint32_t offset, std::uint32_t value) const noexcept { *reg(offset) = value; }

 private:
  [[nodiscard]] volatile std::uint32_t* reg(std::uint32_t offset) const noexcept {
    // Deviation (intentional): integer-to-pointer cast is how MMIO is reached.
    return reinterpret_cast<volatile std::uint32_t*>(base_ + offset);
  }
  std::uintptr_t base_;
};

}  // namespace hal::stm32f4
