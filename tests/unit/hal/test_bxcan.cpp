// hal::stm32f4::BxCan against the register model (bxcan_model.hpp): register values and
// sequences, checked against numbers worked out by hand from RM0090.
#include <CppUTest/TestHarness.h>

#include <cstdio>
#include <optional>
#include <type_traits>

#include "bxcan_model.hpp"
#include "hal/stm32f4/bxcan.hpp"

using hal::CanFilter;
using hal::CanFrame;
using hal::CanState;
using hal::CanStatus;
using hal::stm32f4::BitTiming;
using hal::stm32f4::BxCan;
using hal::stm32f4::BxCanConfig;
using model::BxCanModel;
namespace r = hal::stm32f4::bxcan;

namespace {

CanFrame make(std::uint32_t id, std::uint8_t len, bool ext = false, bool rtr = false) {
  CanFrame f;
  f.id = id;
  f.len = len;
  f.extended = ext;
  f.remote = rtr;
  for (std::uint8_t i = 0; i < len; ++i) f.data[i] = static_cast<std::uint8_t>(0x10 * (i + 1) + len);
  return f;
}

void expect_no_violations(const BxCanModel& m) {
  for (const std::string& v : m.violations) std::printf("\nmodel violation: %s\n", v.c_str());
  LONGS_EQUAL(0, m.violations.size());
}

// Index of the first logged write to `off` at or after position `from`, or -1.
long find_write(const BxCanModel& m, std::uint32_t off, std::size_t from = 0) {
  for (std::size_t i = from; i < m.log.size(); ++i)
    if (m.log[i].write && m.log[i].offset == off) return static_cast<long>(i);
  return -1;
}

}  // namespace

// No heap and no hidden state: the driver owns nothing that needs destroying.
static_assert(std::is_trivially_destructible_v<BxCan<hal::stm32f4::Mmio>>);
static_assert(std::is_final_v<BxCan<hal::stm32f4::Mmio>>);

// ------------------------------------------------------------------ bit timing

TEST_GROUP(BxCanBitTiming){};

TEST(BxCanBitTiming, FiveHundredKbitAt42MHzByHand) {
  // 42 MHz / 500 kbit/s = 84 clocks per bit = 6 (prescaler) x 14 tq.
  // 14 tq = 1 (sync) + 11 (TS1) + 2 (TS2): sample point 12/14 = 85.7 %.
  // BTR = SJW-1 = 1 at [25:24], TS2-1 = 1 at [22:20], TS1-1 = 10 at [19:16], BRP-1 = 5.
  const std::uint32_t expect = (1u << 24) | (1u << 20) | (10u << 16) | 5u;
  LONGS_EQUAL(0x011A0005u, expect);
  const BitTiming t = hal::stm32f4::bit_timing(42'000'000, 500'000);
  LONGS_EQUAL(6, t.prescaler);
  LONGS_EQUAL(14, t.quanta());
  LONGS_EQUAL(857, t.sample_point_permille());
  LONGS_EQUAL(expect, hal::stm32f4::btr_value(t));
}

TEST(BxCanBitTiming, OneMbitAt42MHzByHand) {
  // 42 clocks per bit = 3 x 14 tq, same split: BRP-1 = 2.
  const std::uint32_t expect = (1u << 24) | (1u << 20) | (10u << 16) | 2u;
  const BitTiming t = hal::stm32f4::bit_timing(42'000'000, 1'000'000);
  LONGS_EQUAL(3, t.prescaler);
  LONGS_EQUAL(expect, hal::stm32f4::btr_value(t));
}

TEST(BxCanBitTiming, ExactEightySevenPointFiveWhereTheClockAllowsIt) {
  // 250 kbit/s: 168 clocks = 21 x 8 tq; 1 + 6 + 1: sample point 7/8 = 87.5 %.
  const BitTiming t = hal::stm32f4::bit_timing(42'000'000, 250'000);
  CHECK(t == (BitTiming{21, 6, 1, 1}));
  LONGS_EQUAL(875, t.sample_point_permille());
  LONGS_EQUAL((5u << 16) | 20u, hal::stm32f4::btr_value(t));
  // 8 MHz, 500 kbit/s: 16 tq = 1 + 13 + 2, 87.5 %, SJW 2.
  CHECK(hal::stm32f4::bit_timing(8'000'000, 500'000) == (BitTiming{1, 13, 2, 2}));
}

TEST(BxCanBitTiming, UnreachableRatesAreRefused) {
  LONGS_EQUAL(0, hal::stm32f4::bit_timing(42'000'000, 3'000'000).prescaler);  // above 1 Mbit/s
  // 2 Mbit/s would divide exactly (21 tq at BRP 1): refused as above classical CAN's 1 Mbit/s
  LONGS_EQUAL(0, hal::stm32f4::bit_timing(42'000'000, 2'000'000).prescaler);
  LONGS_EQUAL(0, hal::stm32f4::bit_timing(42'000'000, 1'000'001).prescaler);
  LONGS_EQUAL(0, hal::stm32f4::bit_timing(42'000'000, 900'000).prescaler);    // 46.7 clocks per bit
  LONGS_EQUAL(0, hal::stm32f4::bit_timing(42'000'000, 0).prescaler);
  LONGS_EQUAL(0, hal::stm32f4::bit_timing(42'000'000, 33'333).prescaler);     // not exact
}

TEST(BxCanBitTiming, TestModeBits) {
  const BitTiming t = hal::stm32f4::bit_timing(42'000'000, 500'000);
  LONGS_EQUAL(0x011A0005u | (1u << 30), hal::stm32f4::btr_value(t, true, false));
  LONGS_EQUAL(0x011A0005u | (1u << 31), hal::stm32f4::btr_value(t, false, true));
}

// ------------------------------------------------------------------ init

TEST_GROUP(BxCanInit) {
  std::optional<BxCanModel> m;
  std::optional<BxCan<BxCanModel>> can;
  void setup() override {
    m.emplace();
    can.emplace(*m);
  }
  void teardown() override {
    can.reset();
    m.reset();
  }
};

TEST(BxCanInit, SequenceAndValues) {
  CHECK(can->init(BxCanConfig{}) == CanStatus::ok);
  CHECK(can->started());
  expect_no_violations(*m);
  const auto w = m->writes();
  // 1. wake + request init: SLEEP cleared, INRQ set, DBF kept from reset.
  LONGS_EQUAL(r::MCR, w.at(0).offset);
  LONGS_EQUAL(0x00010001u, w.at(0).value);
  // Then MSR was polled before anything else was written.
  const long mcr1 = find_write(*m, r::MCR);
  const long mcr2 = find_write(*m, r::MCR, static_cast<std::size_t>(mcr1) + 1);
  bool polled = false;
  for (long i = mcr1 + 1; i < mcr2; ++i) polled |= !m->log[static_cast<std::size_t>(i)].write && m->log[static_cast<std::size_t>(i)].offset == r::MSR;
  CHECK(polled);
  // 2. options with INRQ: ABOM | AWUM | TXFP | DBF | INRQ.
  LONGS_EQUAL(r::MCR, w.at(1).offset);
  LONGS_EQUAL(0x00010065u, w.at(1).value);
  // 3. BTR while in init mode (the model rejects it otherwise).
  LONGS_EQUAL(r::BTR, w.at(2).offset);
  LONGS_EQUAL(0x011A0005u, m->btr);
  LONGS_EQUAL(0, m->ier);
  // 4. filters: FINIT with CAN2SB = 14, one accept-all bank 0 on FIFO0, FINIT cleared.
  LONGS_EQUAL(14u << 8, m->fmr & r::FMR_CAN2SB);
  LONGS_EQUAL(0, m->fmr & r::FMR_FINIT);
  LONGS_EQUAL(1, m->fa1r);
  LONGS_EQUAL(1, m->fs1r & 1u);
  LONGS_EQUAL(0, m->fm1r);
  LONGS_EQUAL(0, m->ffa1r);
  LONGS_EQUAL(0, m->bank[0][0]);
  LONGS_EQUAL(0, m->bank[0][1]);
  // 5. normal mode: INRQ cleared last, INAK gone.
  const auto& last = w.back();
  LONGS_EQUAL(r::MCR, last.offset);
  LONGS_EQUAL(0x00010064u, last.value);
  LONGS_EQUAL(0, m->msr() & r::MSR_INAK);
}

TEST(BxCanInit, OptionsMapToMcrBits) {
  BxCanConfig c;
  c.bitrate = 1'000'000;
  c.auto_bus_off_recovery = false;
  c.auto_wakeup = false;
  c.no_auto_retransmit = true;
  c.tx_fifo_order = false;
  c.rx_fifo_locked = true;
  c.debug_freeze = false;
  c.filter_banks = 28;
  CHECK(can->init(c) == CanStatus::ok);
  LONGS_EQUAL(r::MCR_NART | r::MCR_RFLM, m->mcr);
  LONGS_EQUAL(0x011A0002u, m->btr);
  LONGS_EQUAL(28u << 8, m->fmr & r::FMR_CAN2SB);
  LONGS_EQUAL(28, can->filter_capacity());
  expect_no_violations(*m);
}

TEST(BxCanInit, DelayedAcknowledgeIsWaitedFor) {
  m->inak_delay_reads = 50;
  CHECK(can->init(BxCanConfig{}) == CanStatus::ok);
  CHECK(m->msr_reads > 100);  // two waits of 50 reads each
  expect_no_violations(*m);
}

TEST(BxCanInit, NoInitAcknowledgeTimesOutAfterTheBound) {
  m->never_enters_init = true;
  BxCanConfig c;
  c.mode_timeout_polls = 1000;
  CHECK(can->init(c) == CanStatus::timeout);
  LONGS_EQUAL(1000, m->msr_reads);
  CHECK(!can->started());
  LONGS_EQUAL(-1, find_write(*m, r::BTR));  // stopped before touching the timing
  CanFrame f;
  CHECK(can->receive(f) == CanStatus::not_ready);
  CHECK(can->send(make(1, 1)) == CanStatus::not_ready);
}

TEST(BxCanInit, NoRecessiveBitsTimesOutLeavingInit) {
  m->never_leaves_init = true;
  BxCanConfig c;
  c.mode_timeout_polls = 500;
  CHECK(can->init(c) == CanStatus::timeout);
  CHECK(!can->started());
  CHECK(m->in_init());
}

TEST(BxCanInit, BadConfigTouchesNothing) {
  BxCanConfig c;
  c.bitrate = 3'000'000;
  CHECK(can->init(c) == CanStatus::invalid_argument);
  c = BxCanConfig{};
  c.filter_banks = 0;
  CHECK(can->init(c) == CanStatus::invalid_argument);
  c.filter_banks = 29;
  CHECK(can->init(c) == CanStatus::invalid_argument);
  c = BxCanConfig{};
  c.mode_timeout_polls = 0;
  CHECK(can->init(c) == CanStatus::invalid_argument);
  LONGS_EQUAL(0, m->log.size());
}

TEST(BxCanInit, StopRequestsInitMode) {
  CHECK(can->init(BxCanConfig{}) == CanStatus::ok);
  CHECK(can->stop() == CanStatus::ok);
  CHECK(m->in_init());
  CHECK(!can->started());
  CHECK(can->send(make(1, 1)) == CanStatus::not_ready);
}

// ------------------------------------------------------------------ running

TEST_GROUP(BxCan) {
  std::optional<BxCanModel> m;
  std::optional<BxCan<BxCanModel>> can;
  void setup() override {
    m.emplace();
    can.emplace(*m);
    CHECK(can->init(BxCanConfig{}) == CanStatus::ok);
    m->log.clear();
  }
  void teardown() override {
    expect_no_violations(*m);
    can.reset();
    m.reset();
  }
};

TEST(BxCan, FilterBanksFromTheFilterList) {
  const CanFilter flt[3] = {{0x120, 0x7F0, false}, {0x18FF0000u, 0x1FFF0000u, true}, {0x7FF, 0x7FF, false}};
  m->fa1r |= 1u << 20;  // a CAN2 bank: must survive
  m->ffa1r |= 1u << 20;
  CHECK(can->set_filters(flt) == CanStatus::ok);
  // By hand: standard id in bits 31:21, extended in 31:3 with IDE (bit 2); the mask
  // always includes IDE.
  LONGS_EQUAL(0x24000000u, m->bank[0][0]);  // 0x120 << 21
  LONGS_EQUAL(0xFE000004u, m->bank[0][1]);  // 0x7F0 << 21 | IDE
  LONGS_EQUAL(0xC7F80004u, m->bank[1][0]);  // 0x18FF0000 << 3 | IDE
  LONGS_EQUAL(0xFFF80004u, m->bank[1][1]);  // 0x1FFF0000 << 3 | IDE
  LONGS_EQUAL(0xFFE00000u, m->bank[2][0]);
  LONGS_EQUAL(0xFFE00004u, m->bank[2][1]);
  LONGS_EQUAL(0x7u | (1u << 20), m->fa1r);
  LONGS_EQUAL(0x2u | (1u << 20), m->ffa1r);  // bank 1 on FIFO1
  LONGS_EQUAL(0x7u, m->fs1r & 0x3FFFu);
  LONGS_EQUAL(0, m->fm1r & 0x3FFFu);
  LONGS_EQUAL(0, m->fmr & r::FMR_FINIT);
  // FINIT first, FINIT cleared last.
  const auto w = m->writes();
  LONGS_EQUAL(r::FMR, w.front().offset);
  CHECK((w.front().value & r::FMR_FINIT) != 0u);
  LONGS_EQUAL(r::FMR, w.back().offset);

  // What the hardware (model) then accepts:
  LONGS_EQUAL(0, m->bus_frame(make(0x125, 1)));
  LONGS_EQUAL(-1, m->bus_frame(make(0x135, 1)));
  LONGS_EQUAL(1, m->bus_frame(make(0x18FF1234u, 1, true)));
  LONGS_EQUAL(-1, m->bus_frame(make(0x18FE1234u, 1, true)));
  LONGS_EQUAL(0, m->bus_frame(make(0x7FF, 0)));
  LONGS_EQUAL(-1, m->bus_frame(make(0x7FF, 0, true)));       // extended: IDE compared
  LONGS_EQUAL(0, m->bus_frame(make(0x121, 0, false, true)));  // remote: RTR not compared
}

TEST(BxCan, EmptyFilterListAcceptsAll) {
  const CanFilter one[1] = {{0x1, 0x7FF, false}};
  CHECK(can->set_filters(one) == CanStatus::ok);
  LONGS_EQUAL(-1, m->bus_frame(make(0x2, 0)));
  CHECK(can->set_filters({}) == CanStatus::ok);
  LONGS_EQUAL(0, m->bus_frame(make(0x2, 0)));
  LONGS_EQUAL(0, m->bus_frame(make(0x1ABCDEF, 0, true)));
}

TEST(BxCan, TooManyOrBadFiltersWriteNothing) {
  std::array<CanFilter, 15> many{};
  CHECK(can->set_filters(many) == CanStatus::too_many_filters);
  const CanFilter bad[1] = {{0x800, 0x7FF, false}};
  CHECK(can->set_filters(bad) == CanStatus::invalid_argument);
  LONGS_EQUAL(-1, find_write(*m, r::FMR));
  CHECK(can->set_filters(std::span<const CanFilter>(many.data(), 14)) == CanStatus::ok);
}

TEST(BxCan, TransmitUsesTheFreeMailboxesInOrder) {
  const CanFrame a = make(0x123, 8);
  const CanFrame b = make(0x1ABCDEF, 3, true);
  const CanFrame c = make(0x7FF, 0, false, true);
  CHECK(can->send(a) == CanStatus::ok);
  CHECK(can->send(b) == CanStatus::ok);
  CHECK(can->send(c) == CanStatus::ok);
  CHECK(can->send(make(0x1, 1)) == CanStatus::tx_full);
  LONGS_EQUAL(3, m->transmitted.size());
  LONGS_EQUAL(0, m->transmitted_mailbox[0]);
  LONGS_EQUAL(1, m->transmitted_mailbox[1]);
  LONGS_EQUAL(2, m->transmitted_mailbox[2]);
  CHECK(m->transmitted[0] == a);
  CHECK(m->transmitted[1] == b);
  CHECK(m->transmitted[2] == c);
  LONGS_EQUAL(3, can->counters().tx_frames);
  LONGS_EQUAL(1, can->counters().tx_would_block);

  // By hand, mailbox 0: TIR = 0x123 << 21 | TXRQ, TDTR = 8, bytes little-endian.
  const long tir0 = find_write(*m, r::tx_mailbox(0) + r::TIR);
  CHECK(tir0 >= 0);
  LONGS_EQUAL(0x24600001u, m->log[static_cast<std::size_t>(tir0)].value);
  const long tdlr0 = find_write(*m, r::tx_mailbox(0) + r::TDLR);
  LONGS_EQUAL(0x48382818u, m->log[static_cast<std::size_t>(tdlr0)].value);  // 0x18, 0x28, 0x38, 0x48
  CHECK(find_write(*m, r::tx_mailbox(0) + r::TDTR) < tir0);  // TXRQ written last
  CHECK(tdlr0 < tir0);
  CHECK(find_write(*m, r::tx_mailbox(0) + r::TDHR) < tir0);
  // Mailbox 1: extended: EXID << 3 | IDE | TXRQ.
  const long tir1 = find_write(*m, r::tx_mailbox(1) + r::TIR);
  LONGS_EQUAL((0x1ABCDEFu << 3) | 0x4u | 0x1u, m->log[static_cast<std::size_t>(tir1)].value);
  // Mailbox 2: remote: RTR.
  const long tir2 = find_write(*m, r::tx_mailbox(2) + r::TIR);
  LONGS_EQUAL((0x7FFu << 21) | 0x2u | 0x1u, m->log[static_cast<std::size_t>(tir2)].value);

  // Mailbox 1 completes: the next frame goes there, and RQCP1 was acknowledged.
  m->complete_tx(1, true);
  m->log.clear();
  CHECK(can->send(make(0x42, 2)) == CanStatus::ok);
  LONGS_EQUAL(1, m->transmitted_mailbox.back());
  const long ack = find_write(*m, r::TSR);
  CHECK(ack >= 0);
  LONGS_EQUAL(r::TSR_RQCP0 << 8, m->log[static_cast<std::size_t>(ack)].value);  // only RQCP1, never ABRQ
  LONGS_EQUAL(0, m->tsr() & (0xFFu << 8));
  LONGS_EQUAL(0, can->counters().tx_errors);
}

TEST(BxCan, FailedTransmissionsAreCounted) {
  CHECK(can->send(make(0x1, 1)) == CanStatus::ok);
  CHECK(can->send(make(0x2, 1)) == CanStatus::ok);
  m->complete_tx(0, false);        // TERR0
  m->complete_tx(1, false, true);  // ALST1 (NART)
  CanFrame f;
  CHECK(can->receive(f) == CanStatus::empty);  // receive() also services the mailboxes
  LONGS_EQUAL(2, can->counters().tx_errors);
  LONGS_EQUAL(0, m->tsr() & 0xFFFFu);  // acknowledged
}

TEST(BxCan, ReceiveReadsAndReleasesTheOutputMailbox) {
  const CanFrame a = make(0x100, 8);
  const CanFrame b = make(0x1FFFFFFFu, 5, true);
  const CanFrame c = make(0x3, 0, false, true);
  LONGS_EQUAL(0, m->bus_frame(a));
  LONGS_EQUAL(0, m->bus_frame(b));
  LONGS_EQUAL(0, m->bus_frame(c));
  LONGS_EQUAL(3, m->rfr(0) & r::RFR_FMP);
  CanFrame got;
  CHECK(can->receive(got) == CanStatus::ok);
  CHECK(got == a);
  CHECK(can->receive(got) == CanStatus::ok);
  CHECK(got == b);
  CHECK(can->receive(got) == CanStatus::ok);
  CHECK(got == c);
  CHECK(can->receive(got) == CanStatus::empty);
  int rfom = 0;
  for (const auto& acc : m->log)
    if (acc.write && acc.offset == r::RF0R && acc.value == r::RFR_RFOM) ++rfom;
  LONGS_EQUAL(3, rfom);  // one release per frame, nothing else written to RF0R
  LONGS_EQUAL(0, m->fifo_size(0));
  LONGS_EQUAL(3, can->counters().rx_frames);
}

TEST(BxCan, BothFifosAreServedInTurn) {
  const CanFilter flt[2] = {{0x100, 0x700, false}, {0x200, 0x700, false}};  // bank 1 -> FIFO1
  CHECK(can->set_filters(flt) == CanStatus::ok);
  LONGS_EQUAL(0, m->bus_frame(make(0x101, 1)));
  LONGS_EQUAL(0, m->bus_frame(make(0x102, 1)));
  LONGS_EQUAL(1, m->bus_frame(make(0x201, 1)));
  LONGS_EQUAL(1, m->bus_frame(make(0x202, 1)));
  std::uint32_t ids[4] = {};
  for (std::uint32_t& id : ids) {
    CanFrame got;
    CHECK(can->receive(got) == CanStatus::ok);
    id = got.id;
  }
  LONGS_EQUAL(0x101, ids[0]);
  LONGS_EQUAL(0x201, ids[1]);
  LONGS_EQUAL(0x102, ids[2]);
  LONGS_EQUAL(0x202, ids[3]);
}

TEST(BxCan, FifoOverrunIsReportedAndCleared) {
  for (std::uint32_t i = 1; i <= 4; ++i) LONGS_EQUAL(0, m->bus_frame(make(0x10 + i, 1)));  // 4th: FOVR
  CHECK((m->rfr(0) & r::RFR_FOVR) != 0u);
  CanFrame got;
  CHECK(can->receive(got) == CanStatus::overrun);
  LONGS_EQUAL(0, m->rfr(0) & r::RFR_FOVR);
  const long w = find_write(*m, r::RF0R);
  LONGS_EQUAL(r::RFR_FOVR | r::RFR_FULL, m->log[static_cast<std::size_t>(w)].value);  // w1c, no RFOM
  // RFLM = 0: the newest frame replaced the last one.
  const std::uint32_t expect[3] = {0x11, 0x12, 0x14};
  for (std::uint32_t id : expect) {
    CHECK(can->receive(got) == CanStatus::ok);
    LONGS_EQUAL(id, got.id);
  }
  CHECK(can->receive(got) == CanStatus::empty);
  LONGS_EQUAL(1, can->counters().overruns);
  LONGS_EQUAL(1, can->counters().rx_lost);  // at least one frame lost (the replaced one)
  LONGS_EQUAL(3, can->counters().rx_frames);
}

TEST(BxCan, ErrorStatesFromEsr) {
  m->set_esr(100, 20, false, false, 0);
  CHECK(can->state() == CanState::error_active);  // warning level is not a state
  LONGS_EQUAL(100, can->counters().tec);
  m->set_esr(130, 5, false, true, 0);
  CHECK(can->state() == CanState::error_passive);
  LONGS_EQUAL(130, can->counters().tec);
  LONGS_EQUAL(5, can->counters().rec);
  CHECK(can->send(make(0x1, 1)) == CanStatus::ok);  // passive still sends

  m->set_esr(255, 0, true, true, 0);
  CHECK(can->state() == CanState::bus_off);
  CHECK(can->send(make(0x1, 1)) == CanStatus::bus_off);
  CHECK(can->send(make(0x1, 1)) == CanStatus::bus_off);
  hal::CanCounters c = can->counters();
  LONGS_EQUAL(256, c.tec);
  LONGS_EQUAL(1, c.bus_off_events);  // one transition, however often it is seen
  LONGS_EQUAL(2, c.tx_errors);
  LONGS_EQUAL(1, m->transmitted.size());  // nothing loaded while bus-off

  m->set_esr(0, 0, false, false, 0);  // ABOM recovered
  CHECK(can->state() == CanState::error_active);
  CHECK(can->send(make(0x1, 1)) == CanStatus::ok);
}

TEST(BxCan, LastErrorCodesAreCountedOnceAndConsumed) {
  m->set_esr(8, 0, false, false, static_cast<std::uint32_t>(r::Lec::ack));
  CanFrame got;
  CHECK(can->receive(got) == CanStatus::empty);
  LONGS_EQUAL(static_cast<std::uint32_t>(r::Lec::software), (m->esr & r::ESR_LEC) >> r::ESR_LEC_shift);
  CHECK(can->receive(got) == CanStatus::empty);  // LEC = 7 now: not counted again
  hal::CanCounters c = can->counters();
  LONGS_EQUAL(1, c.error_frames);
  LONGS_EQUAL(1, c.tx_errors);
  LONGS_EQUAL(0, c.rx_errors);
  m->set_esr(0, 9, false, false, static_cast<std::uint32_t>(r::Lec::crc));
  CHECK(can->receive(got) == CanStatus::empty);
  c = can->counters();
  LONGS_EQUAL(2, c.error_frames);
  LONGS_EQUAL(1, c.rx_errors);
  LONGS_EQUAL(9, c.rec);
}

TEST(BxCan, InvalidFrameTouchesNoMailbox) {
  CHECK(can->send(make(0x800, 1)) == CanStatus::invalid_frame);
  CanFrame f = make(0x1, 1);
  f.len = 9;
  CHECK(can->send(f) == CanStatus::invalid_frame);
  LONGS_EQUAL(0, m->log.size());
}

// Every last-error code of RM0090 (ESR.LEC, 1..6) against its counter: the three a
// transmitter alone can see (ACK, bit recessive, bit dominant) count as tx_errors, the
// three of the received bit stream (stuff, form, CRC) as rx_errors; each one is one
// error_frame, sampled by receive() and by send() alike. LEC 0 (none) and 7 (set by
// software: consumed) count nothing.
TEST(BxCan, EveryLastErrorCodeCountsInItsDirection) {
  struct Row {
    r::Lec lec;
    std::uint32_t tx, rx;
  };
  const Row rows[] = {{r::Lec::none, 0, 0},          {r::Lec::stuff, 0, 1},
                      {r::Lec::form, 0, 1},          {r::Lec::ack, 1, 0},
                      {r::Lec::bit_recessive, 1, 0}, {r::Lec::bit_dominant, 1, 0},
                      {r::Lec::crc, 0, 1},           {r::Lec::software, 0, 0}};
  for (const bool via_send : {false, true}) {
    for (const Row& row : rows) {
      BxCanModel mm;
      BxCan<BxCanModel> c(mm);
      CHECK(c.init(BxCanConfig{}) == CanStatus::ok);
      const hal::CanCounters before = c.counters();
      mm.set_esr(0, 0, false, false, static_cast<std::uint32_t>(row.lec));
      if (via_send) {
        CHECK(c.send(make(0x10, 2)) == CanStatus::ok);
      } else {
        CanFrame got;
        CHECK(c.receive(got) == CanStatus::empty);
      }
      const hal::CanCounters after = c.counters();
      const std::uint32_t counted = row.tx + row.rx;
      UNSIGNED_LONGS_EQUAL_TEXT(counted, after.error_frames - before.error_frames, "error_frames");
      UNSIGNED_LONGS_EQUAL_TEXT(row.tx, after.tx_errors - before.tx_errors, "tx_errors");
      UNSIGNED_LONGS_EQUAL_TEXT(row.rx, after.rx_errors - before.rx_errors, "rx_errors");
      // A counted code is consumed (LEC = 7 written back); a second sample adds nothing.
      if (counted != 0) {
        LONGS_EQUAL(static_cast<std::uint32_t>(r::Lec::software), (mm.esr & r::ESR_LEC) >> r::ESR_LEC_shift);
      }
      CanFrame got;
      CHECK(c.receive(got) == CanStatus::empty);
      UNSIGNED_LONGS_EQUAL(after.error_frames, c.counters().error_frames);
      expect_no_violations(mm);
    }
  }
}
