// Vehicle-side adapters of the batch runner: the node's PositionSensor and Actuator fed
// by / writing the world's SENSOR_POS, SENSOR_VEL and ACTUATOR frames.
//
// They have the interface and the lockstep semantics of the vehicle process's adapters
// (vehicle::CanSensor / vehicle::CanActuator, host_sim/vehicle/can_io.hpp, H6), which were
// not committed when this was written; once they are, run.cpp can use them instead (same
// calls: on_frame, bind, read; command). Semantics:
//  - a sample is complete when SENSOR_POS and SENSOR_VEL of one seq arrived; bind(k)
//    makes the sample of seq k mod 16 the reading of tick k (read() returns it once as
//    ok, then as stale); the velocity is valid only if the frame says so;
//  - positions are unwrapped next to the previous sample (the first next to the hint,
//    the vehicle's initial position), exact while a vehicle moves < 8192 units a period;
//  - ACTUATOR frames carry seq = cmd.tick mod 16 and the command's mode.
#pragma once

#include <cstdint>
#include <optional>

#include "hal/actuator.hpp"
#include "hal/can_port.hpp"
#include "hal/position_sensor.hpp"
#include "protocol/protocol.hpp"

namespace batch {

class CanSensor final : public hal::PositionSensor {
 public:
  CanSensor(std::uint8_t id, fx::Pos hint_x, fx::Pos hint_y) noexcept : id_(id), hint_x_(hint_x), hint_y_(hint_y) {}

  void on_frame(const hal::CanFrame& f) noexcept {
    const proto::ParsedId p = proto::parse_id(f.id, f.extended);
    if (!p.ok() || p.node != id_) return;
    if (p.kind == proto::Kind::sensor_pos) {
      proto::SensorPos m;
      if (proto::decode(f, m) == proto::DecodeStatus::ok) pos_ = m;
    } else if (p.kind == proto::Kind::sensor_vel) {
      proto::SensorVel m;
      if (proto::decode(f, m) == proto::DecodeStatus::ok) vel_ = m;
    }
  }

  void bind(std::uint32_t tick) noexcept {
    const auto seq = static_cast<std::uint8_t>(tick & (proto::seq_modulus - 1u));
    if (!pos_ || !vel_ || pos_->seq != seq || vel_->seq != seq) return;
    sample_.x = proto::unwrap_position(pos_->x, hint_x_);
    sample_.y = proto::unwrap_position(pos_->y, hint_y_);
    hint_x_ = sample_.x;
    hint_y_ = sample_.y;
    sample_.velocity_valid = vel_->valid;
    sample_.vx = vel_->valid ? vel_->vx : fx::Vel{};
    sample_.vy = vel_->valid ? vel_->vy : fx::Vel{};
    sample_.tick = tick;
    pos_.reset();
    vel_.reset();
    have_ = true;
    fresh_ = true;
  }

  hal::SensorStatus read(hal::PositionSample& out) noexcept override {
    if (!have_) return hal::SensorStatus::no_data;
    out = sample_;
    if (fresh_) {
      fresh_ = false;
      return hal::SensorStatus::ok;
    }
    return hal::SensorStatus::stale;
  }

 private:
  std::uint8_t id_;
  fx::Pos hint_x_, hint_y_;
  std::optional<proto::SensorPos> pos_;
  std::optional<proto::SensorVel> vel_;
  hal::PositionSample sample_{};
  bool have_{false}, fresh_{false};
};

class CanActuator final : public hal::Actuator {
 public:
  CanActuator(std::uint8_t id, hal::CanPort& io) noexcept : id_(id), io_(io) {}

  hal::ActuatorStatus command(const hal::ActuatorCommand& cmd) noexcept override {
    proto::Actuator a;
    a.vehicle = id_;
    a.seq = static_cast<std::uint8_t>(cmd.tick & (proto::seq_modulus - 1u));
    if (cmd.mode == hal::ActuatorCommand::Mode::accel_rate) {
      a.mode = proto::ActuatorMode::accel_rate;
      a.vdot = cmd.v_dot;
    } else {
      a.mode = proto::ActuatorMode::speed_rate;
      a.vdot = cmd.v;
    }
    a.omega = cmd.omega;
    const proto::EncodeResult r = proto::encode(a);
    if (!r.ok()) return hal::ActuatorStatus::unsupported;
    switch (io_.send(r.frame)) {
      case hal::CanStatus::ok: return r.clamped != 0 ? hal::ActuatorStatus::saturated : hal::ActuatorStatus::ok;
      case hal::CanStatus::tx_full: return hal::ActuatorStatus::busy;
      case hal::CanStatus::not_ready:
      case hal::CanStatus::bus_off: return hal::ActuatorStatus::not_ready;
      default: return hal::ActuatorStatus::fault;
    }
  }

 private:
  std::uint8_t id_;
  hal::CanPort& io_;
};

}  // namespace batch
