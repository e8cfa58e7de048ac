// The UAV case over CAN (host_sim/design/uav_link.hpp): the five firmware nodes with the
// autopilot behind their actuator, on in-memory buses in lockstep (the multi-process
// demo's frames and periods), against the single-process model formation-uav.
#pragma GCC diagnostic ignored "-Wnull-dereference"

#include <cmath>
#include <cstdio>

#include "design/uav_link.hpp"
#include "protocol/protocol.hpp"

// CppUTest last: its leak-detector macros must not see the standard headers.
#include <CppUTest/TestHarness.h>

namespace {

struct Diff {
  double pos{0}, alt{0}, ctrl{0};
  double t_ctrl{0}, ctrl_after_1s{0};
};

Diff compare(const design::UavFormationResult& a, const design::UavFormationResult& b) {
  Diff d;
  CHECK_EQUAL(a.trace.size(), b.trace.size());
  for (std::size_t i = 0; i < a.trace.size() && i < b.trace.size(); ++i) {
    const auto& x = a.trace[i];
    const auto& y = b.trace[i];
    CHECK_EQUAL(x.vehicle, y.vehicle);
    DOUBLES_EQUAL(x.t, y.t, 1e-12);
    d.pos = std::max(d.pos, std::hypot(x.north - y.north, x.east - y.east));
    d.alt = std::max(d.alt, std::fabs(x.h - y.h));
    for (std::size_t j = 0; j < 4; ++j) {
      const double e = std::fabs(x.controls[j] - y.controls[j]);
      if (e > d.ctrl) d.t_ctrl = x.t;
      d.ctrl = std::max(d.ctrl, e);
      if (x.t >= 1) d.ctrl_after_1s = std::max(d.ctrl_after_1s, e);
    }
  }
  return d;
}

}  // namespace

TEST_GROUP(UavLink){};

TEST(UavLink, NodeConfigurationsAreValidAndChained) {
  design::UavFormationOptions o;
  for (std::size_t i = 0; i < 5; ++i) {
    const fnode::NodeConfig c = design::uav_node_config(o, i);
    CHECK(c.validate() == fnode::NodeConfigError::ok);
    LONGS_EQUAL(i + 1, c.id);
  }
  LONGS_EQUAL(fnode::no_vehicle, design::uav_node_config(o, 0).lead);
  LONGS_EQUAL(2, design::uav_node_config(o, 2).lead);
  LONGS_EQUAL(1, design::uav_node_config(o, 2).lead_lead);
  LONGS_EQUAL(4, design::uav_node_config(o, 4).lead);
  CHECK_THROWS(std::invalid_argument, design::uav_node_config(o, 5));
}

TEST(UavLink, SensorFramesCarryTheMeasurementWithinTheirResolution) {
  fa::AutopilotInput m{};
  m.u = fx::Vel::from_raw(25 << 16);
  m.phi = fx::Angle::from_raw(1 << 26);
  m.course = fx::Angle::from_raw(-(3 << 28));
  m.h = fx::Dist::from_raw(100 << 16);
  m.speed = fx::Vel::from_raw(24 << 16);
  std::vector<hal::CanFrame> frames;
  design::uav_sensor_frames(3, 17, m, 10.0, -20.0, 25.0, 0.5, frames);
  LONGS_EQUAL(6, frames.size());
  design::AirInput in(3), other(4);
  for (const auto& f : frames) (void)in.on_frame(f);
  for (const auto& f : frames) (void)other.on_frame(f);
  CHECK(in.has(17));
  CHECK(in.has(1));  // seq mod 16
  CHECK_FALSE(in.has(18));
  CHECK_FALSE(other.any());
  LONGS_EQUAL(m.u.raw, in.input().u.raw);
  LONGS_EQUAL(m.phi.raw, in.input().phi.raw);
  LONGS_EQUAL(m.course.raw, in.input().course.raw);
  LONGS_EQUAL(m.h.raw, in.input().h.raw);
  // a malformed frame is counted and does not replace the sample
  hal::CanFrame bad = frames[0];
  bad.len = 6;
  CHECK(in.on_frame(bad));
  LONGS_EQUAL(1, in.rejected());
  CHECK(in.has(17));
}

TEST(UavLink, LockstepOverTheBusFollowsTheSingleProcessModel) {
  design::UavFormationOptions o;
  o.duration = 60;
  const design::UavFormationResult single = design::run_uav_formation(o);
  const design::UavFormationResult bus = design::run_uav_lockstep(o);
  const Diff d = compare(single, bus);
  std::printf("\nUAV over the bus vs single process, 60 s: position %.3g m, altitude %.3g m, controls %.3g (at %.2f s; %.3g after 1 s); "
              "converged %.2f / %.2f s, min separation %.3f / %.3f m, altitude band %.4f / %.4f m\n",
              d.pos, d.alt, d.ctrl, d.t_ctrl, d.ctrl_after_1s, single.convergence_time.value_or(-1), bus.convergence_time.value_or(-1),
              single.min_separation, bus.min_separation, single.alt_dev_max, bus.alt_dev_max);
  // The stated bound (docs/uav.md, "Five firmware processes"): the node's start-up (its
  // lead's state first heard in period 1, then the 25-period blend from the lead's slot to
  // its state) moves the controls by up to 0.018 rad in the first second; afterwards the
  // frames' resolutions (STATE_DEV 1.6 cm / 2 mm/s, the AIR_* fields, AIR_CTRL 6e-5 rad)
  // keep them within 0.0036 rad. Measured 0.34 m, 0.014 m, 0.018 / 0.0035 rad.
  CHECK(d.pos < 0.5);
  CHECK(d.alt < 0.02);
  CHECK(d.ctrl < 0.025);
  CHECK(d.ctrl_after_1s < 0.005);
  CHECK(bus.converged());
  DOUBLES_EQUAL(*single.convergence_time, *bus.convergence_time, 0.1);
  DOUBLES_EQUAL(single.min_separation, bus.min_separation, 0.1);
  DOUBLES_EQUAL(single.alt_dev_max, bus.alt_dev_max, 0.005);
  CHECK(bus.min_separation > 135);
  CHECK(bus.alt_dev_max < 0.3);
}
