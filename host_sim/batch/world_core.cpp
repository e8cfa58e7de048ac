// WorldCore: see world_core.hpp.
#include "batch/world_core.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "batch/fast_convert.hpp"
#include "fixed/host_convert.hpp"
#include "protocol/protocol.hpp"
#include "world/sensor_model.hpp"

namespace sim {

UnicycleState unicycle_step_lean(UnicycleState s, const UnicycleInput& u, double dt, int substeps) noexcept {
  // The same floating-point operations as sim::unicycle_step, in the same order: since
  // psi' = omega and v' = vdot do not depend on the state, stage 3 is evaluated at the
  // angle and speed of stage 2 (s.psi + h/2 omega, s.v + h/2 vdot), so k3 == k2 exactly
  // and one cos/sin pair per substep is saved. tests/unit/batch checks bit equality.
  const double h = dt / substeps;
  const double h2 = h / 2;
  for (int i = 0; i < substeps; ++i) {
    const double c1 = std::cos(s.psi), s1 = std::sin(s.psi);
    const double k1x = s.v * c1, k1y = s.v * s1;
    const double p2 = s.psi + h2 * u.omega, v2 = s.v + h2 * u.vdot;
    const double c2 = std::cos(p2), s2 = std::sin(p2);
    const double k2x = v2 * c2, k2y = v2 * s2;
    const double p4 = s.psi + h * u.omega, v4 = s.v + h * u.vdot;
    const double c4 = std::cos(p4), s4 = std::sin(p4);
    const double k4x = v4 * c4, k4y = v4 * s4;
    s = UnicycleState{s.x + h / 6 * (k1x + 2 * k2x + 2 * k2x + k4x), s.y + h / 6 * (k1y + 2 * k2y + 2 * k2y + k4y),
                      s.psi + h / 6 * (u.omega + 2 * u.omega + 2 * u.omega + u.omega),
                      s.v + h / 6 * (u.vdot + 2 * u.vdot + 2 * u.vdot + u.vdot)};
  }
  return s;
}

WorldCore::WorldCore(const scenario::Scenario& s)
    : s_(s),
      dt_(s.sim.period()),
      substeps_(s.sim.world_substeps),
      send_velocity_(s.estimator.type == scenario::EstimatorType::measured),
      noisy_(s.sensors.position_std > 0 || s.sensors.speed_std > 0 || s.sensors.heading_std > 0) {
  if (s.plant != scenario::Plant::unicycle) throw std::invalid_argument("WorldCore: only the unicycle plant");
  if (substeps_ < 1) throw std::invalid_argument("WorldCore: world_substeps must be >= 1");
  index_of_id_.fill(-1);
  for (std::size_t i = 0; i < s.vehicles.size(); ++i) {
    const scenario::Vehicle& v = s.vehicles[i];
    if (v.id < proto::min_vehicle || v.id > proto::max_vehicle) {
      throw std::invalid_argument("WorldCore: vehicle id " + std::to_string(v.id) + " outside 1..63");
    }
    ids_.push_back(v.id);
    index_of_id_[static_cast<std::size_t>(v.id)] = static_cast<std::int8_t>(i);
    x_.push_back(UnicycleState{v.initial.x, v.initial.y, v.initial.psi, v.initial.v});
    rng_.emplace_back(s.sensors.seed * 0x100000001B3ull + static_cast<std::uint64_t>(v.id));
  }
  u_.assign(x_.size(), UnicycleInput{});
  fresh_.assign(x_.size(), 0);
  stats_.assign(x_.size(), WorldVehicleStats{});
  out_.reserve(1 + 2 * x_.size());
}

const std::vector<WorldFrame>& WorldCore::begin_period() {
  out_.clear();
  const auto seq = static_cast<std::uint8_t>(tick_ & (proto::seq_modulus - 1u));
  out_.push_back(WorldFrame{proto::encode(proto::Sync{tick_}).frame, scenario::Bus::formation});
  for (std::size_t i = 0; i < x_.size(); ++i) {
    const SensedState m = sense(x_[i], s_.sensors, noisy_, rng_[i]);
    const double px = m.x, py = m.y, speed = m.v, head = m.psi;
    const auto node = static_cast<std::uint8_t>(ids_[i]);
    proto::SensorPos p;
    p.vehicle = node;
    p.seq = seq;
    p.x = proto::wrap_position(batch::fast::to_pos(px));
    p.y = proto::wrap_position(batch::fast::to_pos(py));
    out_.push_back(WorldFrame{proto::encode(p).frame, scenario::Bus::io});
    ++stats_[i].sensor_tx;
    // SENSOR_VEL always travels (vehicle::CanSensor completes a sample from both frames),
    // marked "not available" unless the scenario gives the vehicles measured rates.
    proto::SensorVel v;
    v.vehicle = node;
    v.seq = seq;
    if (send_velocity_) {
      v.vx = batch::fast::to_q<16>(speed * std::cos(head));
      v.vy = batch::fast::to_q<16>(speed * std::sin(head));
    }
    v.valid = send_velocity_;
    out_.push_back(WorldFrame{proto::encode(v).frame, scenario::Bus::io});
    ++stats_[i].sensor_tx;
  }
  return out_;
}

void WorldCore::on_io_frame(const hal::CanFrame& f) noexcept {
  const proto::ParsedId p = proto::parse_id(f.id, f.extended);
  if (!p.ok() || p.kind != proto::Kind::actuator || index_of_id_[p.node] < 0) {
    ++ignored_;
    return;
  }
  proto::Actuator m;
  if (proto::decode(f, m) != proto::DecodeStatus::ok) {
    ++ignored_;
    return;
  }
  const auto i = static_cast<std::size_t>(index_of_id_[p.node]);
  if (m.seq != (tick_ & (proto::seq_modulus - 1u))) {
    ++stats_[i].stale_seq;
    return;
  }
  double vdot = batch::fast::to_double(m.vdot);
  // A speed set-point is reached within the period (an ideal speed loop): the constant
  // acceleration that takes v to the set-point over dt.
  if (m.mode == proto::ActuatorMode::speed_rate) vdot = (vdot - x_[i].v) / dt_;
  u_[i] = UnicycleInput{vdot, batch::fast::to_double(m.omega)};
  fresh_[i] = 1;
  ++stats_[i].actuator_rx;
}

void WorldCore::end_period() noexcept {
  for (std::size_t i = 0; i < x_.size(); ++i) {
    if (fresh_[i] == 0) ++stats_[i].late;
    fresh_[i] = 0;
    x_[i] = unicycle_step_lean(x_[i], u_[i], dt_, substeps_);
  }
  ++tick_;
}

}  // namespace sim
