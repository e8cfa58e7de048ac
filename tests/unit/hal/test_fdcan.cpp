// hal::stm32g4::FdCan against the FDCAN model (fdcan_model.hpp): bit timing worked out by
// hand from RM0440 §44.4.3/§44.4.8, the init sequence, message RAM element layouts, FD
// frames with bit-rate switching, filtering, overruns, error codes and bus-off recovery.
#include <CppUTest/TestHarness.h>

#include <cstdio>
#include <type_traits>
#include <vector>

#include "fdcan_model.hpp"
#include "hal/can_fd.hpp"
#include "hal/stm32g4/fdcan.hpp"

using hal::CanFdFrame;
using hal::CanFilter;
using hal::CanFrame;
using hal::CanState;
using hal::CanStatus;
using hal::stm32g4::FdCan;
using hal::stm32g4::FdCanConfig;
using hal::stm32g4::FdTiming;
using hal::stm32g4::PhaseTiming;
using model::FdCanModel;
namespace g = hal::stm32g4::fdcan;

namespace {

CanFdFrame fd_frame(std::uint32_t id, std::uint8_t len, bool brs = true, bool ext = false) {
  CanFdFrame f;
  f.id = id;
  f.len = len;
  f.fd = true;
  f.brs = brs;
  f.extended = ext;
  for (std::uint8_t i = 0; i < len; ++i) f.data[i] = static_cast<std::uint8_t>(3 * i + len);
  return f;
}

CanFdFrame classic_fd(std::uint32_t id, std::uint8_t len, bool ext = false) {
  CanFdFrame f = fd_frame(id, len, false, ext);
  f.fd = false;
  return f;
}

CanFrame frame(std::uint32_t id, std::uint8_t len, bool ext = false) {
  CanFrame f;
  f.id = id;
  f.len = len;
  f.extended = ext;
  for (std::uint8_t i = 0; i < len; ++i) f.data[i] = static_cast<std::uint8_t>(0x11 * (i + 1));
  return f;
}

void expect_no_violations(const FdCanModel& m) {
  for (const std::string& v : m.violations) std::printf("\nmodel violation: %s\n", v.c_str());
  LONGS_EQUAL(0, m.violations.size());
}

std::uint32_t last_reg_write(const FdCanModel& m, std::uint32_t off) {
  std::uint32_t v = 0xFFFFFFFFu;
  for (const auto& a : m.log)
    if (a.write && !a.ram && a.where == off) v = a.value;
  return v;
}

}  // namespace

static_assert(std::is_trivially_destructible_v<FdCan<hal::stm32g4::Mmio>>);
static_assert(std::is_final_v<FdCan<hal::stm32g4::Mmio>>);
static_assert(std::is_base_of_v<hal::CanPort, FdCan<hal::stm32g4::Mmio>>);

// ------------------------------------------------------------------ the FD frame type
TEST_GROUP(CanFdFrame){};

TEST(CanFdFrame, DlcTableOfIso11898) {
  const std::uint8_t lens[16] = {0, 1, 2, 3, 4, 5, 6, 7, 8, 12, 16, 20, 24, 32, 48, 64};
  for (std::uint8_t dlc = 0; dlc < 16; ++dlc) {
    LONGS_EQUAL(lens[dlc], hal::fd_len(dlc, true));
    LONGS_EQUAL(dlc, hal::fd_dlc(lens[dlc]));
    LONGS_EQUAL(dlc > 8 ? 8 : dlc, hal::fd_len(dlc, false));
  }
  for (int len : {9, 13, 33, 63, 65}) LONGS_EQUAL(0xFF, hal::fd_dlc(static_cast<std::uint8_t>(len)));
}

TEST(CanFdFrame, Validity) {
  CHECK(hal::is_valid(fd_frame(0x7FF, 64)));
  CHECK_FALSE(hal::is_valid(fd_frame(0x800, 8)));
  CHECK(hal::is_valid(fd_frame(0x1FFFFFFF, 12, true, true)));
  CHECK_FALSE(hal::is_valid(fd_frame(0x10, 9)));
  CanFdFrame c = classic_fd(0x10, 8);
  CHECK(hal::is_valid(c));
  c.brs = true;  // no bit-rate switch in a classical frame
  CHECK_FALSE(hal::is_valid(c));
  c = classic_fd(0x10, 12);
  CHECK_FALSE(hal::is_valid(c));
}

// ------------------------------------------------------------------ bit timing
TEST_GROUP(FdCanBitTiming){};

// 170 MHz, 500 kbit/s / 2 Mbit/s. Common prescaler p: p = 1 gives 85 data quanta (> 49,
// DTSEG1 + DTSEG2 + 1 at most 32 + 16 + 1), p = 2: 42.5, p = 3: 170 MHz / 3 not whole,
// p = 4: 21.25, p = 5: 34 MHz -> 68 nominal and 17 data quanta. Nominal: 80 % of 68 =
// 54.4 -> sample after quantum 54: TSEG1 53, TSEG2 14 (54/68 = 79.4 %), SJW 14. Data:
// 75 % of 17 = 12.75 -> 13: TSEG1 12, TSEG2 4 (13/17 = 76.5 %), SJW 4. TDCO = 5 * 13 = 65.
TEST(FdCanBitTiming, FiveHundredKbitTwoMbitAt170MHzByHand) {
  const FdTiming t = hal::stm32g4::fd_bit_timing(170'000'000, 500'000, 2'000'000);
  CHECK(t.nominal == (PhaseTiming{5, 53, 14, 14}));
  CHECK(t.data == (PhaseTiming{5, 12, 4, 4}));
  LONGS_EQUAL(794, t.nominal.sample_point_permille());
  LONGS_EQUAL(765, t.data.sample_point_permille());
  CHECK(t.tdc);
  LONGS_EQUAL(65, t.tdco);
  // NBTP: NSJW 13 << 25 | NBRP 4 << 16 | NTSEG1 52 << 8 | NTSEG2 13.
  UNSIGNED_LONGS_EQUAL((13u << 25) | (4u << 16) | (52u << 8) | 13u, hal::stm32g4::nbtp_value(t));
  UNSIGNED_LONGS_EQUAL(0x1A04340Du, hal::stm32g4::nbtp_value(t));
  // DBTP: TDC | DBRP 4 << 16 | DTSEG1 11 << 8 | DTSEG2 3 << 4 | DSJW 3.
  UNSIGNED_LONGS_EQUAL((1u << 23) | (4u << 16) | (11u << 8) | (3u << 4) | 3u, hal::stm32g4::dbtp_value(t));
}

TEST(FdCanBitTiming, ClassicalOnlyUsesTheNominalPrescalerRange) {
  // 1 Mbit/s from 170 MHz: p = 1 -> 170 quanta: TSEG1 135, TSEG2 34 (136/170 = 80 %).
  const FdTiming t = hal::stm32g4::fd_bit_timing(170'000'000, 1'000'000, 0);
  CHECK(t.valid());
  CHECK(t.nominal == (PhaseTiming{1, 135, 34, 34}));
  UNSIGNED_LONGS_EQUAL((33u << 25) | (134u << 8) | 33u, hal::stm32g4::nbtp_value(t));
  LONGS_EQUAL(0, t.data.prescaler);
  CHECK_FALSE(t.tdc);
  UNSIGNED_LONGS_EQUAL(g::DBTP_reset_value, hal::stm32g4::dbtp_value(t));
}

TEST(FdCanBitTiming, HsiFallbackAt16MHz) {
  // The G474 image's fallback (docs/board.md): p = 1, 32 nominal quanta (80 % -> 25.6 ->
  // after quantum 26: TSEG1 25, TSEG2 6), 8 data quanta (75 % -> 6: TSEG1 5, TSEG2 2),
  // TDCO = 1 * 6.
  const FdTiming t = hal::stm32g4::fd_bit_timing(16'000'000, 500'000, 2'000'000);
  CHECK(t.nominal == (PhaseTiming{1, 25, 6, 6}));
  CHECK(t.data == (PhaseTiming{1, 5, 2, 2}));
  LONGS_EQUAL(6, t.tdco);
  UNSIGNED_LONGS_EQUAL(0x0A001805u, hal::stm32g4::nbtp_value(t));
  UNSIGNED_LONGS_EQUAL(0x00800411u, hal::stm32g4::dbtp_value(t));
}

TEST(FdCanBitTiming, SlowDataPhaseHasNoDelayCompensation) {
  // 160 MHz, 500 k / 800 k: p = 5 -> 64 and 40 quanta; below 1 Mbit/s no TDC.
  const FdTiming t = hal::stm32g4::fd_bit_timing(160'000'000, 500'000, 800'000);
  CHECK(t.valid());
  LONGS_EQUAL(5, t.nominal.prescaler);
  LONGS_EQUAL(40, t.data.quanta());
  CHECK_FALSE(t.tdc);
  LONGS_EQUAL(0, hal::stm32g4::dbtp_value(t) & g::DBTP_TDC);
}

TEST(FdCanBitTiming, UnreachableRatesAreRefused) {
  CHECK_FALSE(hal::stm32g4::fd_bit_timing(170'000'000, 2'000'000, 0).valid());         // nominal > 1 Mbit/s
  CHECK_FALSE(hal::stm32g4::fd_bit_timing(170'000'000, 500'000, 250'000).valid());     // data < nominal
  CHECK_FALSE(hal::stm32g4::fd_bit_timing(170'000'000, 500'000, 10'000'000).valid());  // data > 8 Mbit/s
  CHECK_FALSE(hal::stm32g4::fd_bit_timing(170'000'000, 500'000, 3'000'000).valid());   // no common prescaler
  CHECK_FALSE(hal::stm32g4::fd_bit_timing(0, 500'000, 2'000'000).valid());
}

// ------------------------------------------------------------------ init
TEST_GROUP(FdCanInit) {
  FdCanModel m;
  FdCan<FdCanModel> can{m};
};

TEST(FdCanInit, SequenceAndValues) {
  LONGS_EQUAL(static_cast<int>(CanStatus::ok), static_cast<int>(can.init({})));
  expect_no_violations(m);
  CHECK(can.started());
  CHECK_FALSE(m.in_init());
  UNSIGNED_LONGS_EQUAL(0x1A04340Du, m.nbtp);
  UNSIGNED_LONGS_EQUAL(0x00840B33u, m.dbtp);
  UNSIGNED_LONGS_EQUAL(65u << g::TDCR_TDCO_shift, m.tdcr);
  UNSIGNED_LONGS_EQUAL(0u, m.txbc);  // Tx FIFO, not queue
  UNSIGNED_LONGS_EQUAL(0u, m.ie);
  // Accept all into FIFO 0, no filter elements.
  UNSIGNED_LONGS_EQUAL(0u, m.rxgfc);
  UNSIGNED_LONGS_EQUAL(g::CCCR_FDOE | g::CCCR_BRSE, m.cccr());
  for (std::uint32_t w = 0; w < g::ram_words; ++w) UNSIGNED_LONGS_EQUAL(0u, m.ram[w]);
  // The first register write requests INIT, CCE comes after INIT read back as 1, the last
  // write clears INIT.
  const auto w = m.reg_writes();
  CHECK(w.size() >= 3);
  UNSIGNED_LONGS_EQUAL(g::CCCR, w.front().where);
  CHECK((w.front().value & g::CCCR_INIT) != 0u);
  CHECK((w.front().value & g::CCCR_CCE) == 0u);
  UNSIGNED_LONGS_EQUAL(g::CCCR, w.back().where);
  UNSIGNED_LONGS_EQUAL(0u, w.back().value & (g::CCCR_INIT | g::CCCR_CCE));
}

TEST(FdCanInit, OptionsMapToCccrBits) {
  FdCanConfig c{};
  c.data_bitrate = 0;
  c.no_auto_retransmit = true;
  c.transmit_pause = true;
  c.protocol_exception_off = true;
  LONGS_EQUAL(static_cast<int>(CanStatus::ok), static_cast<int>(can.init(c)));
  expect_no_violations(m);
  UNSIGNED_LONGS_EQUAL(g::CCCR_FDOE | g::CCCR_DAR | g::CCCR_TXP | g::CCCR_PXHD, m.cccr());
  c.fd = false;
  LONGS_EQUAL(static_cast<int>(CanStatus::ok), static_cast<int>(can.init(c)));
  UNSIGNED_LONGS_EQUAL(g::CCCR_DAR | g::CCCR_TXP | g::CCCR_PXHD, m.cccr());
}

TEST(FdCanInit, DelayedInitIsWaitedFor) {
  m.init_delay_reads = 50;
  LONGS_EQUAL(static_cast<int>(CanStatus::ok), static_cast<int>(can.init({})));
  expect_no_violations(m);
}

TEST(FdCanInit, StuckInitTimesOutAfterTheBound) {
  m.init_stuck = true;
  // At reset INIT reads 1 already; make it read 0 and stick there.
  FdCanConfig c{};
  c.mode_timeout_polls = 40;
  m.init_stuck = false;
  LONGS_EQUAL(static_cast<int>(CanStatus::ok), static_cast<int>(can.init(c)));
  m.init_stuck = true;
  const std::size_t before = m.log.size();
  LONGS_EQUAL(static_cast<int>(CanStatus::timeout), static_cast<int>(can.init(c)));
  CHECK_FALSE(can.started());
  std::size_t cccr_reads = 0;
  for (std::size_t i = before; i < m.log.size(); ++i)
    if (!m.log[i].write && !m.log[i].ram && m.log[i].where == g::CCCR) ++cccr_reads;
  LONGS_EQUAL(1 + 40, cccr_reads);  // the read-modify-write of INIT, then the bounded wait
  CanFrame f = frame(1, 1);
  LONGS_EQUAL(static_cast<int>(CanStatus::not_ready), static_cast<int>(can.send(f)));
}

TEST(FdCanInit, BadConfigTouchesNothing) {
  FdCanConfig c{};
  c.data_bitrate = 3'000'000;
  LONGS_EQUAL(static_cast<int>(CanStatus::invalid_argument), static_cast<int>(can.init(c)));
  c = FdCanConfig{};
  c.fd = false;  // a data bit rate without FD
  LONGS_EQUAL(static_cast<int>(CanStatus::invalid_argument), static_cast<int>(can.init(c)));
  c = FdCanConfig{};
  c.mode_timeout_polls = 0;
  LONGS_EQUAL(static_cast<int>(CanStatus::invalid_argument), static_cast<int>(can.init(c)));
  LONGS_EQUAL(0, m.log.size());
}

// ------------------------------------------------------------------ running
TEST_GROUP(FdCan) {
  FdCanModel m;
  FdCan<FdCanModel> can{m};
  void setup() override { LONGS_EQUAL(static_cast<int>(CanStatus::ok), static_cast<int>(can.init({}))); }
  void teardown() override { expect_no_violations(m); }
};

TEST(FdCan, ClassicalFrameElementLayout) {
  CanFrame f = frame(0x123, 5);
  LONGS_EQUAL(static_cast<int>(CanStatus::ok), static_cast<int>(can.send(f)));
  // T0: standard ID in bits 28:18; T1: DLC 5, no FDF, no BRS; data little-endian.
  UNSIGNED_LONGS_EQUAL(0x123u << 18, m.ram[g::tx_element(0)]);
  UNSIGNED_LONGS_EQUAL(5u << 16, m.ram[g::tx_element(0) + 1]);
  UNSIGNED_LONGS_EQUAL(0x44332211u, m.ram[g::tx_element(0) + 2]);
  UNSIGNED_LONGS_EQUAL(0x00000055u, m.ram[g::tx_element(0) + 3]);
  UNSIGNED_LONGS_EQUAL(1u, last_reg_write(m, g::TXBAR));
  LONGS_EQUAL(1, m.transmitted.size());
  CHECK_FALSE(m.transmitted[0].fd);
  LONGS_EQUAL(5, m.transmitted[0].len);
  LONGS_EQUAL(0x123, m.transmitted[0].id);
  LONGS_EQUAL(1, can.counters().tx_frames);
}

TEST(FdCan, SixtyFourByteFdFramesWithBitRateSwitch) {
  const CanFdFrame f = fd_frame(0x1ABCDE, 64, true, true);
  LONGS_EQUAL(static_cast<int>(CanStatus::ok), static_cast<int>(can.send_fd(f)));
  UNSIGNED_LONGS_EQUAL(0x1ABCDEu | g::E0_XTD, m.ram[g::tx_element(0)]);
  UNSIGNED_LONGS_EQUAL((15u << 16) | g::E1_FDF | g::E1_BRS, m.ram[g::tx_element(0) + 1]);
  LONGS_EQUAL(1, m.transmitted.size());
  CHECK(m.transmitted[0] == f);
  // 12 bytes without BRS: DLC 9.
  const CanFdFrame h = fd_frame(0x42, 12, false);
  LONGS_EQUAL(static_cast<int>(CanStatus::ok), static_cast<int>(can.send_fd(h)));
  UNSIGNED_LONGS_EQUAL((9u << 16) | g::E1_FDF, m.ram[g::tx_element(1) + 1]);
  CHECK(m.transmitted[1] == h);
}

TEST(FdCan, InvalidFramesWriteNothing) {
  const std::size_t before = m.log.size();
  LONGS_EQUAL(static_cast<int>(CanStatus::invalid_frame), static_cast<int>(can.send_fd(fd_frame(0x10, 9))));
  CanFdFrame c = classic_fd(0x10, 8);
  c.brs = true;
  LONGS_EQUAL(static_cast<int>(CanStatus::invalid_frame), static_cast<int>(can.send_fd(c)));
  CanFrame f = frame(0x800, 1);
  LONGS_EQUAL(static_cast<int>(CanStatus::invalid_frame), static_cast<int>(can.send(f)));
  LONGS_EQUAL(before, m.log.size());
}

TEST(FdCan, FdFramesRefusedWhenTheControllerRunsClassical) {
  FdCanConfig c{};
  c.fd = false;
  c.data_bitrate = 0;
  LONGS_EQUAL(static_cast<int>(CanStatus::ok), static_cast<int>(can.init(c)));
  LONGS_EQUAL(static_cast<int>(CanStatus::invalid_frame), static_cast<int>(can.send_fd(fd_frame(0x10, 8, false))));
  LONGS_EQUAL(static_cast<int>(CanStatus::ok), static_cast<int>(can.send_fd(classic_fd(0x10, 8))));
}

TEST(FdCan, TxFifoFillsInOrderAndReportsFull) {
  m.bus_acks = false;
  for (std::uint32_t i = 0; i < 3; ++i) {
    LONGS_EQUAL(static_cast<int>(CanStatus::ok), static_cast<int>(can.send(frame(0x100 + i, 1))));
  }
  LONGS_EQUAL(static_cast<int>(CanStatus::tx_full), static_cast<int>(can.send(frame(0x200, 1))));
  LONGS_EQUAL(3, m.transmitted_buffer.size());
  for (std::uint32_t i = 0; i < 3; ++i) LONGS_EQUAL(i, m.transmitted_buffer[i]);
  const hal::CanCounters c = can.counters();
  LONGS_EQUAL(3, c.tx_frames);
  LONGS_EQUAL(1, c.tx_would_block);
  m.complete_pending();
  LONGS_EQUAL(static_cast<int>(CanStatus::ok), static_cast<int>(can.send(frame(0x201, 1))));
  LONGS_EQUAL(0, m.transmitted_buffer.back());  // wraps to buffer 0
}

TEST(FdCan, ReceivesFdFramesIntact) {
  CanFdFrame in = fd_frame(0x321, 48);
  in.esi = true;
  LONGS_EQUAL(0, m.bus_frame(in));
  CanFdFrame out{};
  LONGS_EQUAL(static_cast<int>(CanStatus::ok), static_cast<int>(can.receive_fd(out)));
  CHECK(out == in);
  LONGS_EQUAL(0, m.fill(0));
  LONGS_EQUAL(static_cast<int>(CanStatus::empty), static_cast<int>(can.receive_fd(out)));
  LONGS_EQUAL(1, can.counters().rx_frames);
}

TEST(FdCan, ClassicalReceiveSkipsFdFramesAndCountsThem) {
  LONGS_EQUAL(0, m.bus_frame(fd_frame(0x10, 16)));
  LONGS_EQUAL(0, m.bus_frame(classic_fd(0x11, 3)));
  CanFrame out{};
  LONGS_EQUAL(static_cast<int>(CanStatus::ok), static_cast<int>(can.receive(out)));
  LONGS_EQUAL(0x11, out.id);
  LONGS_EQUAL(3, out.len);
  const hal::CanCounters c = can.counters();
  LONGS_EQUAL(1, c.rx_frames);
  LONGS_EQUAL(1, c.rx_lost);
  LONGS_EQUAL(static_cast<int>(CanStatus::empty), static_cast<int>(can.receive(out)));
}

TEST(FdCan, RemoteFramesKeepTheirFlag) {
  CanFrame r = frame(0x55, 0);
  r.remote = true;
  LONGS_EQUAL(static_cast<int>(CanStatus::ok), static_cast<int>(can.send(r)));
  CHECK(m.transmitted_remote.back());
  LONGS_EQUAL(0, m.bus_frame(classic_fd(0x56, 0), true));
  CanFrame out{};
  LONGS_EQUAL(static_cast<int>(CanStatus::ok), static_cast<int>(can.receive(out)));
  CHECK(out.remote);
}

TEST(FdCan, FiltersRouteLikeTheContractSays) {
  const CanFilter list[] = {{0x100, 0x7F0, false}, {0x200, 0x7FF, false}, {0x100, 0x1FFFFFF0, true}};
  LONGS_EQUAL(static_cast<int>(CanStatus::ok), static_cast<int>(can.set_filters(list)));
  // Elements: standard 0 -> FIFO 0, standard 1 -> FIFO 1, extended (list index 2) -> FIFO 0.
  UNSIGNED_LONGS_EQUAL((2u << 30) | (1u << 27) | (0x100u << 16) | 0x7F0u, m.ram[g::ram_flssa]);
  UNSIGNED_LONGS_EQUAL((2u << 30) | (2u << 27) | (0x200u << 16) | 0x7FFu, m.ram[g::ram_flssa + 1]);
  UNSIGNED_LONGS_EQUAL((1u << 29) | 0x100u, m.ram[g::ram_flesa]);
  UNSIGNED_LONGS_EQUAL((2u << 30) | 0x1FFFFFF0u, m.ram[g::ram_flesa + 1]);
  UNSIGNED_LONGS_EQUAL((2u << 16) | (1u << 24) | (2u << 4) | (2u << 2), m.rxgfc);
  CHECK_FALSE(m.in_init());
  LONGS_EQUAL(0, m.bus_frame(classic_fd(0x10F, 1)));
  LONGS_EQUAL(1, m.bus_frame(classic_fd(0x200, 1)));
  LONGS_EQUAL(-1, m.bus_frame(classic_fd(0x201, 1)));
  LONGS_EQUAL(0, m.bus_frame(classic_fd(0x105, 1, true)));
  LONGS_EQUAL(-1, m.bus_frame(classic_fd(0x200, 1, true)));  // the format is always compared
  // Each accepted frame passes the software rule too.
  for (std::uint32_t id : {0x10Fu, 0x200u}) CHECK(hal::matches_any(list, frame(id, 1)));
  CHECK_FALSE(hal::matches_any(list, frame(0x201, 1)));
}

TEST(FdCan, EmptyFilterListAcceptsEverything) {
  const CanFilter one[] = {{0x1, 0x7FF, false}};
  LONGS_EQUAL(static_cast<int>(CanStatus::ok), static_cast<int>(can.set_filters(one)));
  LONGS_EQUAL(static_cast<int>(CanStatus::ok), static_cast<int>(can.set_filters({})));
  UNSIGNED_LONGS_EQUAL(0u, m.rxgfc);
  LONGS_EQUAL(0, m.bus_frame(classic_fd(0x7FF, 1)));
  LONGS_EQUAL(0, m.bus_frame(fd_frame(0x1FFFFFFF, 64, true, true)));
}

TEST(FdCan, TooManyOrBadFiltersChangeNothing) {
  std::vector<CanFilter> std_list(29, CanFilter{0x1, 0x7FF, false});
  std::vector<CanFilter> ext_list(9, CanFilter{0x1, 0x1FFFFFFF, true});
  const std::size_t before = m.log.size();
  LONGS_EQUAL(static_cast<int>(CanStatus::too_many_filters), static_cast<int>(can.set_filters(std_list)));
  LONGS_EQUAL(static_cast<int>(CanStatus::too_many_filters), static_cast<int>(can.set_filters(ext_list)));
  const CanFilter bad[] = {{0x800, 0x7FF, false}};
  LONGS_EQUAL(static_cast<int>(CanStatus::invalid_argument), static_cast<int>(can.set_filters(bad)));
  LONGS_EQUAL(before, m.log.size());
  std_list.pop_back();
  LONGS_EQUAL(static_cast<int>(CanStatus::ok), static_cast<int>(can.set_filters(std_list)));
  LONGS_EQUAL(28, can.filter_capacity());
}

TEST(FdCan, BothFifosAreServedInTurn) {
  const CanFilter list[] = {{0x100, 0x7FF, false}, {0x200, 0x7FF, false}};
  LONGS_EQUAL(static_cast<int>(CanStatus::ok), static_cast<int>(can.set_filters(list)));
  m.bus_frame(classic_fd(0x100, 1));
  m.bus_frame(classic_fd(0x100, 2));
  m.bus_frame(classic_fd(0x200, 3));
  std::vector<std::uint32_t> order;
  CanFdFrame out{};
  while (can.receive_fd(out) == CanStatus::ok) order.push_back(out.id * 10u + out.len);
  LONGS_EQUAL(3, order.size());
  LONGS_EQUAL(0x100 * 10 + 1, order[0]);
  LONGS_EQUAL(0x200 * 10 + 3, order[1]);  // FIFO 1 in between
  LONGS_EQUAL(0x100 * 10 + 2, order[2]);
}

TEST(FdCan, FifoOverrunIsReportedOnceAndCleared) {
  for (std::uint8_t i = 1; i <= 4; ++i) m.bus_frame(classic_fd(0x10, i));  // the 4th is lost
  CanFdFrame out{};
  LONGS_EQUAL(static_cast<int>(CanStatus::overrun), static_cast<int>(can.receive_fd(out)));
  for (std::uint8_t i = 1; i <= 3; ++i) {
    LONGS_EQUAL(static_cast<int>(CanStatus::ok), static_cast<int>(can.receive_fd(out)));
    LONGS_EQUAL(i, out.len);
  }
  LONGS_EQUAL(static_cast<int>(CanStatus::empty), static_cast<int>(can.receive_fd(out)));
  const hal::CanCounters c = can.counters();
  LONGS_EQUAL(1, c.overruns);
  LONGS_EQUAL(1, c.rx_lost);
}

TEST(FdCan, ErrorCodesAreCountedInTheirDirectionAndNotLostToStateReads) {
  m.set_lec(static_cast<std::uint32_t>(g::Lec::ack), static_cast<std::uint32_t>(g::Lec::crc));
  LONGS_EQUAL(static_cast<int>(CanState::error_active), static_cast<int>(can.state()));  // consumes PSR
  CanFdFrame out{};
  LONGS_EQUAL(static_cast<int>(CanStatus::empty), static_cast<int>(can.receive_fd(out)));
  hal::CanCounters c = can.counters();
  LONGS_EQUAL(2, c.error_frames);
  LONGS_EQUAL(1, c.tx_errors);
  LONGS_EQUAL(1, c.rx_errors);
  LONGS_EQUAL(static_cast<int>(CanStatus::empty), static_cast<int>(can.receive_fd(out)));
  c = can.counters();
  LONGS_EQUAL(2, c.error_frames);  // counted once
  m.psr |= g::PSR_EP;
  m.ecr = (100u << g::ECR_REC_shift) | 130u;
  LONGS_EQUAL(static_cast<int>(CanState::error_passive), static_cast<int>(can.state()));
  LONGS_EQUAL(130, can.counters().tec);
  LONGS_EQUAL(100, can.counters().rec);
  m.ecr = g::ECR_RP | (127u << g::ECR_REC_shift);
  LONGS_EQUAL(128, can.counters().rec);
}

TEST(FdCan, BusOffRecoversAutomatically) {
  m.go_bus_off();
  LONGS_EQUAL(static_cast<int>(CanState::bus_off), static_cast<int>(can.state()));
  LONGS_EQUAL(256, can.counters().tec);
  LONGS_EQUAL(static_cast<int>(CanStatus::bus_off), static_cast<int>(can.send(frame(1, 1))));
  CHECK(m.recovery_started);  // INIT cleared by the driver
  CHECK_FALSE(m.in_init());
  hal::CanCounters c = can.counters();
  LONGS_EQUAL(1, c.bus_off_events);
  LONGS_EQUAL(1, c.tx_errors);
  LONGS_EQUAL(static_cast<int>(CanStatus::bus_off), static_cast<int>(can.send(frame(1, 1))));
  LONGS_EQUAL(1, can.counters().bus_off_events);  // one event, however often it is seen
  m.finish_recovery();
  LONGS_EQUAL(static_cast<int>(CanState::error_active), static_cast<int>(can.state()));
  LONGS_EQUAL(static_cast<int>(CanStatus::ok), static_cast<int>(can.send(frame(1, 1))));
  LONGS_EQUAL(1, m.transmitted.size());
}

TEST(FdCan, BusOffWithManualRecovery) {
  FdCanConfig cfg{};
  cfg.auto_bus_off_recovery = false;
  LONGS_EQUAL(static_cast<int>(CanStatus::ok), static_cast<int>(can.init(cfg)));
  LONGS_EQUAL(static_cast<int>(CanStatus::invalid_argument), static_cast<int>(can.recover()));
  m.go_bus_off();
  LONGS_EQUAL(static_cast<int>(CanStatus::bus_off), static_cast<int>(can.send(frame(1, 1))));
  CHECK(m.in_init());
  CHECK_FALSE(m.recovery_started);
  LONGS_EQUAL(static_cast<int>(CanStatus::ok), static_cast<int>(can.recover()));
  CHECK(m.recovery_started);
  m.finish_recovery();
  LONGS_EQUAL(static_cast<int>(CanStatus::ok), static_cast<int>(can.send(frame(1, 1))));
}

TEST(FdCan, StopGoesOffTheBus) {
  LONGS_EQUAL(static_cast<int>(CanStatus::ok), static_cast<int>(can.stop()));
  CHECK(m.in_init());
  CanFdFrame out{};
  LONGS_EQUAL(static_cast<int>(CanStatus::not_ready), static_cast<int>(can.receive_fd(out)));
  LONGS_EQUAL(static_cast<int>(CanStatus::not_ready), static_cast<int>(can.send_fd(fd_frame(1, 8))));
}
