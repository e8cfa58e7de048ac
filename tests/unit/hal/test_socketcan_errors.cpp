// hal::SocketCanPort's error-frame classification (apply_error_frame, what receive()
// does with each error frame the kernel delivers), without a CAN interface: one row per
// error class the HAL counts, each applied to a fresh port, the counters compared
// field by field. The same frames go through a vcan socket in
// tests/integration/test_socketcan.cpp (ErrorFramesAreClassified, EveryCountedClass...).
#include <CppUTest/TestHarness.h>

#include <linux/can.h>
#include <linux/can/error.h>

#include <array>
#include <cstdint>

#include "hal/linux/socketcan_port.hpp"

using hal::CanCounters;
using hal::CanState;
using hal::CanStatus;
using hal::SocketCanPort;

namespace {

struct Row {
  const char* name;
  std::uint32_t cls;
  std::array<std::uint8_t, 8> data;
  std::uint32_t tx_errors, rx_errors, rx_lost;
  CanState state;
  bool overrun;  // receive() reports an overrun
};

// data[1]: controller status, data[2]: protocol error type, data[6..7]: TEC, REC.
const Row kRows[] = {
    {"tx timeout", CAN_ERR_TX_TIMEOUT, {}, 1, 0, 0, CanState::error_active, false},
    {"no ack", CAN_ERR_ACK, {}, 1, 0, 0, CanState::error_active, false},
    {"protocol, tx", CAN_ERR_PROT, {0, 0, CAN_ERR_PROT_BIT0 | CAN_ERR_PROT_TX, 0, 0, 0, 0, 0}, 1, 0, 0,
     CanState::error_active, false},
    {"protocol, rx", CAN_ERR_PROT, {0, 0, CAN_ERR_PROT_FORM, 0, 0, 0, 0, 0}, 0, 1, 0, CanState::error_active, false},
    {"controller tx overflow", CAN_ERR_CRTL, {0, CAN_ERR_CRTL_TX_OVERFLOW, 0, 0, 0, 0, 0, 0}, 1, 0, 0,
     CanState::error_active, false},
    {"controller rx overflow", CAN_ERR_CRTL, {0, CAN_ERR_CRTL_RX_OVERFLOW, 0, 0, 0, 0, 0, 0}, 0, 0, 1,
     CanState::error_active, true},
    {"controller rx passive", CAN_ERR_CRTL, {0, CAN_ERR_CRTL_RX_PASSIVE, 0, 0, 0, 0, 0, 0}, 0, 0, 0,
     CanState::error_passive, false},
    {"controller tx passive", CAN_ERR_CRTL, {0, CAN_ERR_CRTL_TX_PASSIVE, 0, 0, 0, 0, 0, 0}, 0, 0, 0,
     CanState::error_passive, false},
    {"bus off", CAN_ERR_BUSOFF, {}, 0, 0, 0, CanState::bus_off, false},
    {"lost arbitration (not an error of ours)", CAN_ERR_LOSTARB, {}, 0, 0, 0, CanState::error_active, false},
    {"bus error (no detail)", CAN_ERR_BUSERROR, {}, 0, 0, 0, CanState::error_active, false},
    // One frame with several classes: TX timeout and missing ACK are one failed
    // transmission (one count), the controller's TX overflow another.
    {"tx timeout + ack + tx overflow", CAN_ERR_TX_TIMEOUT | CAN_ERR_ACK | CAN_ERR_CRTL,
     {0, CAN_ERR_CRTL_TX_OVERFLOW, 0, 0, 0, 0, 0, 0}, 2, 0, 0, CanState::error_active, false},
    {"protocol tx + rx overflow", CAN_ERR_PROT | CAN_ERR_CRTL,
     {0, CAN_ERR_CRTL_RX_OVERFLOW, CAN_ERR_PROT_STUFF | CAN_ERR_PROT_TX, 0, 0, 0, 0, 0}, 1, 0, 1,
     CanState::error_active, true},
};

}  // namespace

TEST_GROUP(SocketCanErrors){};

TEST(SocketCanErrors, EachCountedClassInItsCounter) {
  for (const Row& row : kRows) {
    SocketCanPort p;  // closed: apply_error_frame needs no socket
    std::uint8_t data[8];
    for (int i = 0; i < 8; ++i) data[i] = row.data[static_cast<std::size_t>(i)];
    p.apply_error_frame(CAN_ERR_FLAG | row.cls, data);
    const CanCounters c = p.counters();
    UNSIGNED_LONGS_EQUAL_TEXT(1, c.error_frames, row.name);
    UNSIGNED_LONGS_EQUAL_TEXT(row.tx_errors, c.tx_errors, row.name);
    UNSIGNED_LONGS_EQUAL_TEXT(row.rx_errors, c.rx_errors, row.name);
    UNSIGNED_LONGS_EQUAL_TEXT(row.rx_lost, c.rx_lost, row.name);
    UNSIGNED_LONGS_EQUAL_TEXT(row.state == CanState::bus_off ? 1 : 0, c.bus_off_events, row.name);
    CHECK_TEXT(p.state() == row.state, row.name);
    hal::CanFrame f;
    const CanStatus s = p.receive(f);  // closed port: an overrun still pending first
    CHECK_TEXT(s == (row.overrun ? CanStatus::overrun : CanStatus::not_ready), row.name);
    UNSIGNED_LONGS_EQUAL_TEXT(row.overrun ? 1 : 0, p.counters().overruns, row.name);
  }
}

TEST(SocketCanErrors, CountersRestartAndBusOffSequence) {
  SocketCanPort p;
  const std::uint8_t cnt[8] = {0, CAN_ERR_CRTL_TX_WARNING, 0, 0, 0, 0, 97, 12};
  p.apply_error_frame(CAN_ERR_FLAG | CAN_ERR_CRTL | CAN_ERR_CNT, cnt);
  LONGS_EQUAL(97, p.counters().tec);
  LONGS_EQUAL(12, p.counters().rec);
  CHECK(p.state() == CanState::error_active);  // warning is not a state
  const std::uint8_t none[8] = {};
  p.apply_error_frame(CAN_ERR_FLAG | CAN_ERR_BUSOFF, none);
  p.apply_error_frame(CAN_ERR_FLAG | CAN_ERR_BUSOFF, none);  // seen twice: one transition
  CHECK(p.state() == CanState::bus_off);
  LONGS_EQUAL(256, p.counters().tec);
  LONGS_EQUAL(1, p.counters().bus_off_events);
  // Passive while bus-off does not leave bus-off.
  const std::uint8_t passive[8] = {0, CAN_ERR_CRTL_TX_PASSIVE, 0, 0, 0, 0, 0, 0};
  p.apply_error_frame(CAN_ERR_FLAG | CAN_ERR_CRTL, passive);
  CHECK(p.state() == CanState::bus_off);
  p.apply_error_frame(CAN_ERR_FLAG | CAN_ERR_RESTARTED, none);
  CHECK(p.state() == CanState::error_active);
  LONGS_EQUAL(0, p.counters().tec);
  LONGS_EQUAL(0, p.counters().rec);
  const std::uint8_t active[8] = {0, CAN_ERR_CRTL_ACTIVE, 0, 0, 0, 0, 0, 0};
  p.apply_error_frame(CAN_ERR_FLAG | CAN_ERR_CRTL, passive);
  CHECK(p.state() == CanState::error_passive);
  p.apply_error_frame(CAN_ERR_FLAG | CAN_ERR_CRTL, active);
  CHECK(p.state() == CanState::error_active);
  LONGS_EQUAL(7, p.counters().error_frames);
  LONGS_EQUAL(0, p.counters().tx_errors);
  LONGS_EQUAL(0, p.counters().rx_errors);
}
