// formation-monitor's model: frames encoded with the project's codec go in, the rows and
// the bus figures come out (host_sim/monitor/fleet_view.hpp).
#include <string>

#include "fixed/host_convert.hpp"
#include "monitor/fleet_view.hpp"
#include "protocol/messages.hpp"

// Last: CppUTest's leak detector redefines operator new, which the standard headers
// above must not see.
#include <CppUTest/TestHarness.h>

namespace {

const proto::DevScale kScale = proto::DevScale::nondimensional();

hal::CanFrame state_dev(std::uint8_t id, double dx, double dy) {
  proto::StateDev m;
  m.vehicle = id;
  m.dx = fx::host::to_q<16>(dx);
  m.dy = fx::host::to_q<16>(dy);
  m.dvx = fx::host::to_q<16>(0.5);
  const proto::EncodeResult r = proto::encode(m, kScale);
  CHECK(r.ok());
  return r.frame;
}

hal::CanFrame status(std::uint8_t id, proto::Mode mode, std::uint8_t unknown_ids) {
  proto::Status m;
  m.vehicle = id;
  m.mode = mode;
  m.law = proto::Law::luenberger;
  m.faults = 0x04;
  m.rejects[static_cast<std::size_t>(proto::Reject::unknown_id)] = unknown_ids;
  const proto::EncodeResult r = proto::encode(m);
  CHECK(r.ok());
  return r.frame;
}

}  // namespace

TEST_GROUP(FleetView){};

TEST(FleetView, RowsFromStateAndStatus) {
  monitor::FleetView v(kScale, 500000.0);
  for (int k = 0; k < 100; ++k) v.ingest(0.01 * k, state_dev(3, 0.3, -0.4));
  v.ingest(0.5, status(3, proto::Mode::lead_lost, 0));
  CHECK_EQUAL(1u, v.vehicles().size());
  const monitor::VehicleRow& r = v.vehicles().at(3);
  CHECK(r.has_state && r.has_status);
  DOUBLES_EQUAL(0.5, r.spacing_error(), 1e-4);  // |(0.3, -0.4)| at the wire's 2^-14
  DOUBLES_EQUAL(0.5, r.dvx, 2e-4);
  CHECK(r.mode == proto::Mode::lead_lost);
  CHECK(r.law == proto::Law::luenberger);
  CHECK_EQUAL(0x04, r.faults);
  CHECK_EQUAL(100u, r.state_frames);
  const std::string table = v.render(0.995, false);
  CHECK(table.find("lead-lost") != std::string::npos);
  CHECK(table.find("luenberger") != std::string::npos);
  CHECK(table.find("  100  ") != std::string::npos);  // 100 STATE_DEV in the last second
  CHECK(table.find("\x1b[") == std::string::npos);     // no control codes unless asked
  CHECK(v.render(0.995, true).rfind("\x1b[H\x1b[2J", 0) == 0);
}

TEST(FleetView, RejectCountersAccumulateAcrossTheirWrap) {
  monitor::FleetView v(kScale, 500000.0);
  v.ingest(0.0, status(2, proto::Mode::normal, 120));
  v.ingest(1.0, status(2, proto::Mode::normal, 127));
  v.ingest(2.0, status(2, proto::Mode::normal, 5));  // 127 -> 5 modulo 128: 6 more
  CHECK_EQUAL(120u + 7u + 6u, v.vehicles().at(2).rejects_total());
}

TEST(FleetView, UndecodedFramesAreCountedByReason) {
  monitor::FleetView v(kScale, 500000.0);
  hal::CanFrame f = state_dev(4, 0.1, 0.1);
  f.len = 7;  // a STATE_DEV must have 8 bytes
  v.ingest(0.0, f);
  hal::CanFrame e{};
  e.id = 0x1234567;
  e.extended = true;
  v.ingest(0.0, e);
  CHECK_EQUAL(2u, v.frames());
  CHECK_EQUAL(2u, v.undecoded());
  CHECK(v.vehicles().empty());
  const std::string table = v.render(0.0, false);
  CHECK(table.find("wrong length 1") != std::string::npos);
  CHECK(table.find("unknown id 1") != std::string::npos);
}

TEST(FleetView, BusLoadPerBusOverTheLastSecond) {
  monitor::FleetView v(kScale, 500000.0);
  for (int k = 0; k < 100; ++k) v.ingest(0.01 * k, state_dev(1, 0, 0), "vcan0");
  // 8-byte frame: 47 + 64 + floor(97 / 4) = 135 bits worst case; 100 of them per second.
  CHECK_EQUAL(135u, monitor::frame_bits(state_dev(1, 0, 0)));
  DOUBLES_EQUAL(100 * 135 / 500000.0, v.bus_load(0.995, "vcan0"), 1e-12);
  DOUBLES_EQUAL(0.0, v.bus_load(0.995, "vcan1"), 0.0);
  DOUBLES_EQUAL(0.0, v.bus_load(5.0, "vcan0"), 0.0);  // all older than a second
}

TEST_GROUP(CandumpLine){};

TEST(CandumpLine, ReadsClassicalAndRemoteFrames) {
  std::string why;
  const auto a = monitor::parse_candump_line("(1700000000.250000) vcan0 241#0011223344556677", why);
  CHECK(a.has_value());
  DOUBLES_EQUAL(1700000000.25, a->t, 1e-6);
  STRCMP_EQUAL("vcan0", a->iface.c_str());
  CHECK_EQUAL(0x241u, a->frame.id);
  CHECK_EQUAL(8, a->frame.len);
  CHECK_EQUAL(0x77, a->frame.data[7]);
  CHECK(!a->frame.extended);
  const auto b = monitor::parse_candump_line("(0.000000) can1 12345678#R", why);
  CHECK(b.has_value() && b->frame.extended && b->frame.remote);
  const auto c = monitor::parse_candump_line("(1.5) vcan0 100#\n", why);
  CHECK(c.has_value() && c->frame.len == 0);
}

TEST(CandumpLine, NamesWhatIsWrong) {
  const char* bad[][2] = {
      {"1.0 vcan0 100#00", "expected '('"},
      {"(1.0 vcan0 100#00", "without ')'"},
      {"(x) vcan0 100#00", "bad time stamp"},
      {"(1.0) vcan0", "interface name and a frame"},
      {"(1.0) vcan0 10000", "without '#'"},
      {"(1.0) vcan0 800#00", "above 0x7FF"},
      {"(1.0) vcan0 1G0#00", "bad identifier"},
      {"(1.0) vcan0 100#001", "hex pairs"},
      {"(1.0) vcan0 100#00112233445566778899", "hex pairs"},
      {"(1.0) vcan0 100#zz", "bad data byte"},
      {"(1.0) vcan0 100##1001122", "CAN FD"},
  };
  for (const auto& b : bad) {
    std::string why;
    CHECK_FALSE(monitor::parse_candump_line(b[0], why).has_value());
    if (why.find(b[1]) == std::string::npos) FAIL((std::string(b[0]) + " -> " + why).c_str());
  }
}
