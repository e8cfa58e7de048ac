// Golden-vector op for firmware/node: the whole vehicle application. Two VehicleNodes
// (V1 on the reference, V2 one slot behind V1) on the heap-free fake CAN bus
// (hal/fake), each flying a unicycle integrated in fixed point (forward Euler with
// fx::sincos, so the closed loop runs identically on host and target), one step per
// control period: sensors -> frames -> law -> actuators -> frames -> bus -> plants.
// The input is the tick; the outputs are both commands, modes and the follower's
// position. Recorded on the host along ticks 0, 1, 2, ...; the target replays them.
#pragma once

#include <array>
#include <cstdint>
#include <optional>

#include "fixed/fixed.hpp"
#include "fixed/fixed_math.hpp"
#include "golden/golden.hpp"
#include "golden/ops_control.hpp"
#include "hal/actuator.hpp"
#include "hal/clock.hpp"
#include "hal/fake/fake_bus.hpp"
#include "hal/position_sensor.hpp"
#include "node/node_config.hpp"
#include "node/vehicle_node.hpp"

namespace golden::node {

/// A unicycle in fixed point: x' = v cos psi, y' = v sin psi, psi' = omega, v' = v_dot.
struct Plant {
  fx::Pos x{}, y{};
  fx::Angle psi{};
  fx::Vel v{};

  /// One forward-Euler step of dt (Q30 seconds) with the held command.
  void step(const hal::ActuatorCommand& c, fx::Coef dt) noexcept {
    const fx::CosSin cs = fx::sincos(psi);
    x = x.plus(fx::mul<30>(fx::mul<16>(v, cs.cos), dt));
    y = y.plus(fx::mul<30>(fx::mul<16>(v, cs.sin), dt));
    psi = fx::angle_add(psi, fx::mul<29>(c.omega, dt));
    v = v + fx::mul<16>(c.v_dot, dt);
  }
};

/// The plant's sample is formed by prepare() (before the node's period, as a sensor
/// driver's interrupt would), so that read() costs what a real driver's does: a copy.
/// (The plant model's sincos is no part of the node's period.)
class PlantSensor final : public hal::PositionSensor {
 public:
  const Plant* plant{nullptr};
  std::uint32_t tick{0};
  void prepare() noexcept {
    if (plant == nullptr) return;
    const fx::CosSin cs = fx::sincos(plant->psi);
    sample_ = hal::PositionSample{};
    sample_.x = plant->x;
    sample_.y = plant->y;
    sample_.vx = fx::mul<16>(plant->v, cs.cos);
    sample_.vy = fx::mul<16>(plant->v, cs.sin);
    sample_.velocity_valid = true;
    sample_.tick = tick;
  }
  hal::SensorStatus read(hal::PositionSample& out) noexcept override {
    if (plant == nullptr) return hal::SensorStatus::no_data;
    out = sample_;
    return hal::SensorStatus::ok;
  }

 private:
  hal::PositionSample sample_{};
};

class HeldActuator final : public hal::Actuator {
 public:
  hal::ActuatorCommand last{};
  hal::ActuatorStatus command(const hal::ActuatorCommand& c) noexcept override {
    last = c;
    return hal::ActuatorStatus::ok;
  }
};

[[nodiscard]] constexpr fnode::NodeConfig node_config(std::uint8_t id) noexcept {
  fnode::NodeConfig c{};
  c.id = id;
  const bool follower = id != 1;
  c.lead = follower ? std::uint8_t{1} : fnode::no_vehicle;
  c.controller = control::controller_config(fc::Law::LeaderFollower, fc::RateSource::Measured, follower);
  c.init = control::controller_init();
  c.reference = control::kReference;
  return c;
}

struct ChainOut {
  fx::Accel v_dot1;
  fx::Rate omega1;
  fx::Accel v_dot2;
  fx::Rate omega2;
  proto::Mode mode1;
  proto::Mode mode2;
  fx::Pos x2, y2;
  std::uint16_t frames2;  ///< frames V2 took from its port this period
};

struct Chain {
  using Bus = hal::fake::FakeBus<3, 16, 32>;
  static inline constexpr fnode::NodeConfig kCfg1 = node_config(1);
  static inline constexpr fnode::NodeConfig kCfg2 = node_config(2);
  static inline std::optional<Bus> bus{};
  static inline std::array<Plant, 2> plant{};
  static inline std::array<PlantSensor, 2> sensor{};
  static inline std::array<HeldActuator, 2> actuator{};
  static inline std::optional<fnode::VehicleNode> n1{};
  static inline std::optional<fnode::VehicleNode> n2{};

  static void reset() noexcept {
    n1.reset();
    n2.reset();
    bus.emplace(1);
    plant[0] = Plant{fx::Pos::from_raw((std::int64_t{1} << 32) / 50), fx::Pos::from_raw(-(std::int64_t{1} << 32) / 50),
                     fx::Angle::from_raw(0), fx::Vel::from_raw(32768)};
    plant[1] = Plant{control::kFollowerX0, control::kFollowerY0, fx::Angle::from_raw(107374182),  // 0.2 rad
                     fx::Vel::from_raw(19661)};                                                   // 0.3
    for (std::size_t i = 0; i < 2; ++i) {
      sensor[i].plant = &plant[i];
      actuator[i].last = hal::ActuatorCommand{};
    }
    n1.emplace(kCfg1, bus->port(0), sensor[0], actuator[0]);
    n2.emplace(kCfg2, bus->port(1), sensor[1], actuator[1]);
  }

  /// One control period at tick k (both nodes, the bus, both plants).
  static ChainOut step(std::uint32_t k) noexcept {
    sensor[0].tick = k;
    sensor[1].tick = k;
    sensor[0].prepare();
    sensor[1].prepare();
    const fnode::StepReport& r1 = n1->step(hal::Tick{k, 0, 0});
    const fnode::StepReport& r2 = n2->step(hal::Tick{k, 0, 0});
    bus->step();
    const ChainOut out{actuator[0].last.v_dot, actuator[0].last.omega, actuator[1].last.v_dot,
                       actuator[1].last.omega, r1.mode, r2.mode, plant[1].x, plant[1].y, r2.frames_taken};
    plant[0].step(actuator[0].last, kCfg1.controller.period);
    plant[1].step(actuator[1].last, kCfg2.controller.period);
    return out;
  }
};

}  // namespace golden::node

template <>
struct golden::Codec<golden::node::ChainOut>
    : golden::Fields<&golden::node::ChainOut::v_dot1, &golden::node::ChainOut::omega1,
                     &golden::node::ChainOut::v_dot2, &golden::node::ChainOut::omega2,
                     &golden::node::ChainOut::mode1, &golden::node::ChainOut::mode2, &golden::node::ChainOut::x2,
                     &golden::node::ChainOut::y2, &golden::node::ChainOut::frames2> {};

namespace golden {

inline constexpr SeqOp kNodeSeq[] = {
    seq<&node::Chain::step, &node::Chain::reset, Dom::kPos>("VehicleNode chain V1 -> V2 on the fake bus"),
};

inline constexpr Group kNodeGroup{"node", nullptr, 0, kNodeSeq, sizeof(kNodeSeq) / sizeof(kNodeSeq[0])};

}  // namespace golden
