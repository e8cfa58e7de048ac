// Vehicle-side adapters of the batch runner: the node's PositionSensor and Actuator on
// a CAN port of the io bus, speaking the world's SENSOR_POS / SENSOR_VEL / ACTUATOR
// frames (firmware/protocol). They stand in for the simulator's vehicle-process adapters
// (host_sim/vehicle/, H6) until those exist; the frames are the same either way, since
// both sides use the protocol's encoders and decoders.
//
// CanSensor::read() drains its port (at most `budget` frames), keeps the newest
// SENSOR_POS / SENSOR_VEL addressed to its vehicle, and reports ok once per new sample:
// a position frame and, when velocity is expected, the velocity frame with the same seq.
// Positions are unwrapped next to the previous sample (the first one next to 0), exact
// while a vehicle moves less than 8192 units between samples.
#pragma once

#include <cstdint>

#include "hal/actuator.hpp"
#include "hal/can_port.hpp"
#include "hal/position_sensor.hpp"
#include "protocol/protocol.hpp"

namespace batch {

class CanSensor final : public hal::PositionSensor {
 public:
  CanSensor(hal::CanPort& port, std::uint8_t vehicle, bool expect_velocity) noexcept
      : port_(port), vehicle_(vehicle), expect_velocity_(expect_velocity) {}

  /// The lockstep tick the next sample belongs to (written into PositionSample::tick).
  void set_tick(std::uint32_t tick) noexcept { tick_ = tick; }

  hal::SensorStatus read(hal::PositionSample& out) noexcept override {
    bool got = false;
    for (int n = 0; n < budget; ++n) {
      hal::CanFrame f;
      const hal::CanStatus st = port_.receive(f);
      if (st == hal::CanStatus::empty) break;
      if (st != hal::CanStatus::ok) continue;
      const proto::ParsedId p = proto::parse_id(f.id, f.extended);
      if (!p.ok() || p.node != vehicle_) continue;
      if (p.kind == proto::Kind::sensor_pos) {
        proto::SensorPos m;
        if (proto::decode(f, m) != proto::DecodeStatus::ok) continue;
        pos_seq_ = m.seq;
        pending_.x = proto::unwrap_position(m.x, have_ ? last_.x : fx::Pos{});
        pending_.y = proto::unwrap_position(m.y, have_ ? last_.y : fx::Pos{});
        have_pos_ = true;
      } else if (p.kind == proto::Kind::sensor_vel) {
        proto::SensorVel m;
        if (proto::decode(f, m) != proto::DecodeStatus::ok || !m.valid) continue;
        vel_seq_ = m.seq;
        pending_.vx = m.vx;
        pending_.vy = m.vy;
        have_vel_ = true;
      }
      if (have_pos_ && (!expect_velocity_ || (have_vel_ && vel_seq_ == pos_seq_))) {
        last_ = pending_;
        last_.velocity_valid = expect_velocity_;
        last_.tick = tick_;
        have_ = true;
        have_pos_ = have_vel_ = false;
        got = true;
      }
    }
    if (!have_) return hal::SensorStatus::no_data;
    out = last_;
    return got ? hal::SensorStatus::ok : hal::SensorStatus::stale;
  }

  static constexpr int budget = 8;

 private:
  hal::CanPort& port_;
  std::uint8_t vehicle_;
  bool expect_velocity_;
  bool have_{false}, have_pos_{false}, have_vel_{false};
  std::uint8_t pos_seq_{0}, vel_seq_{0};
  std::uint32_t tick_{0};
  hal::PositionSample pending_{}, last_{};
};

/// ACTUATOR frames with seq = low 4 bits of the command's tick.
class CanActuator final : public hal::Actuator {
 public:
  CanActuator(hal::CanPort& port, std::uint8_t vehicle) noexcept : port_(port), vehicle_(vehicle) {}

  hal::ActuatorStatus command(const hal::ActuatorCommand& cmd) noexcept override {
    if (cmd.mode != hal::ActuatorCommand::Mode::accel_rate) return hal::ActuatorStatus::unsupported;
    proto::Actuator m;
    m.vehicle = vehicle_;
    m.seq = static_cast<std::uint8_t>(cmd.tick & (proto::seq_modulus - 1u));
    m.vdot = cmd.v_dot;
    m.omega = cmd.omega;
    const proto::EncodeResult r = proto::encode(m);
    if (!r.ok()) return hal::ActuatorStatus::fault;
    last_ = cmd;
    switch (port_.send(r.frame)) {
      case hal::CanStatus::ok: return r.clamped != 0 ? hal::ActuatorStatus::saturated : hal::ActuatorStatus::ok;
      case hal::CanStatus::tx_full: return hal::ActuatorStatus::busy;
      default: return hal::ActuatorStatus::not_ready;
    }
  }

  [[nodiscard]] const hal::ActuatorCommand& last() const noexcept { return last_; }

 private:
  hal::CanPort& port_;
  std::uint8_t vehicle_;
  hal::ActuatorCommand last_{};
};

}  // namespace batch
