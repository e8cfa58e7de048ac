// The UAV case over CAN: see uav_link.hpp and docs/uav.md.
#include "design/uav_link.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <random>
#include <stdexcept>

#include "fixed/host_convert.hpp"
#include "hal/fake/fake_bus.hpp"
#include "node/vehicle_node.hpp"
#include "protocol/protocol.hpp"
#include "protocol/reference.hpp"
#include "vehicle/can_io.hpp"

namespace design {

namespace air = proto::air;

namespace {

constexpr std::uint8_t seq_of(std::uint32_t tick) { return static_cast<std::uint8_t>(tick & (proto::seq_modulus - 1u)); }

FormationSpec uav_spec(const UavFormationOptions& opt, const std::vector<UavVehicleInit>& veh) {
  FormationSpec f;
  f.reference = ReferenceParams{{0, 0}, {opt.trim_speed, 0}, {0, 0}};
  for (std::size_t i = 0; i < veh.size(); ++i) f.vehicles.push_back(VehicleSpec{"V" + std::to_string(i + 1), veh[i].lead, veh[i].slot});
  return f;
}

PhysicalParams uav_base(const UavFormationOptions& opt) {
  PhysicalParams base;
  base.rate_hz = opt.rate_hz;
  base.law = fc::Law::LeaderFollower;
  base.rate_source = fc::RateSource::Measured;
  base.lf = case_gains(4, opt.K, opt.V, opt.lead_weight);
  base.transform = TransformParams{opt.a_max, opt.omega_max, opt.v_min, 0};
  return base;
}

}  // namespace

std::vector<UavVehicleInit> uav_vehicles(const UavFormationOptions& opt) {
  return opt.vehicles.empty() ? paper_uav_vehicles(100, opt.trim_speed) : opt.vehicles;
}

sim::AircraftState uav_initial_state(const UavFormationOptions& opt, const AutopilotDesign& apd, std::size_t i) {
  const std::vector<UavVehicleInit> veh = uav_vehicles(opt);
  const UavVehicleInit& v = veh.at(i);
  const Eigen::Vector3d wind{opt.wind[0], opt.wind[1], 0};
  sim::EulerState xe = sim::to_euler(apd.trim.x);
  xe(sim::ePn) = v.slot[0] + v.pos_error[0];
  xe(sim::ePe) = v.slot[1] + v.pos_error[1];
  xe(sim::ePd) = -(opt.trim_altitude + v.alt_error);
  xe(sim::eU) *= v.speed / opt.trim_speed;
  xe(sim::eW) *= v.speed / opt.trim_speed;
  xe(sim::ePsi) = v.heading;
  sim::AircraftState x0 = sim::from_euler(xe);
  x0.segment<3>(sim::kU) += sim::rotation(x0.segment<4>(sim::kE0)).transpose() * wind;
  return x0;
}

fnode::NodeConfig uav_node_config(const UavFormationOptions& opt, std::size_t i) {
  const std::vector<UavVehicleInit> veh = uav_vehicles(opt);
  if (i >= veh.size() || veh.size() > proto::max_vehicle) throw std::invalid_argument("uav_node_config: no such aircraft");
  const FormationSpec f = uav_spec(opt, veh);
  const std::vector<PhysicalParams> pv = formation_params(f, uav_base(opt));
  const AutopilotDesign apd = design_autopilot(sim::AircraftParams{}, opt.trim_speed, opt.trim_altitude, opt.rate_hz);
  const Eigen::Vector3d wind{opt.wind[0], opt.wind[1], 0};
  PhysicalParams p = pv[i];
  p.transform.heading0 = measure(uav_initial_state(opt, apd, i), wind).course;
  fnode::NodeConfig n;
  n.id = static_cast<std::uint8_t>(i + 1);
  const int lead = veh[i].lead;
  n.lead = lead >= 0 ? static_cast<std::uint8_t>(lead + 1) : fnode::no_vehicle;
  if (lead >= 0 && veh[static_cast<std::size_t>(lead)].lead >= 0) {
    n.lead_lead = static_cast<std::uint8_t>(veh[static_cast<std::size_t>(lead)].lead + 1);
  }
  n.controller = make_controller_config(p);
  n.reference = make_reference(f.reference, static_cast<unsigned>(std::lround(opt.rate_hz)));
  n.t0_tick = 0;
  n.scale = proto::DevScale::metre();
  proto::ReferenceDesc d;
  d.x0 = fx::host::to_pos(0);
  d.y0 = fx::host::to_pos(0);
  d.vx0 = fx::host::to_q<16>(opt.trim_speed);
  d.vy0 = fx::host::to_q<16>(0);
  d.t0_tick = 0;
  d.period_us = static_cast<std::uint32_t>(std::lround(1e6 / opt.rate_hz));
  d.scale = n.scale;
  n.ref_check = proto::reference_check(d);
  n.check_reference = true;
  n.max_frame_age_ticks = proto::max_state_age;
  n.status_period_ticks = static_cast<std::uint32_t>(std::max(1L, std::lround(opt.rate_hz / 5)));
  n.ref_check_period_ticks = static_cast<std::uint32_t>(std::max(1L, std::lround(opt.rate_hz)));
  const fnode::NodeConfigError e = n.validate();
  if (e != fnode::NodeConfigError::ok) {
    throw std::invalid_argument("aircraft " + std::to_string(i + 1) + ": node configuration invalid: " + fnode::to_string(e));
  }
  return n;
}

void uav_sensor_frames(std::uint8_t id, std::uint32_t tick, const fa::AutopilotInput& m, double north, double east,
                       double vn, double ve, std::vector<hal::CanFrame>& out) {
  const std::uint8_t s = seq_of(tick);
  out.push_back(air::encode(air::Attitude{id, s, m.phi, m.theta, m.psi}).frame);
  out.push_back(air::encode(air::Rates{id, s, m.p, m.q, m.r}).frame);
  out.push_back(air::encode(air::BodyVel{id, s, m.u, m.v, m.w}).frame);
  out.push_back(air::encode(air::AltTrack{id, s, m.h, m.speed, m.course}).frame);
  out.push_back(proto::encode(proto::SensorPos{id, s, proto::wrap_position(fx::host::to_pos(north)),
                                               proto::wrap_position(fx::host::to_pos(east))}).frame);
  proto::SensorVel sv;
  sv.vehicle = id;
  sv.seq = s;
  sv.vx = fx::host::to_q<16>(vn);
  sv.vy = fx::host::to_q<16>(ve);
  sv.valid = true;
  out.push_back(proto::encode(sv).frame);
}

// ---------------------------------------------------------------- AirInput

bool AirInput::on_frame(const hal::CanFrame& f) {
  const air::ParsedAirId p = air::parse_id(f.id, f.extended);
  if (!p.ok || p.vehicle != id_ || p.kind == air::Kind::controls) return false;
  bool ok = false;
  switch (p.kind) {
    case air::Kind::attitude: {
      air::Attitude m;
      if ((ok = air::decode(f, m) == proto::DecodeStatus::ok)) att_ = m;
      break;
    }
    case air::Kind::rates: {
      air::Rates m;
      if ((ok = air::decode(f, m) == proto::DecodeStatus::ok)) rates_ = m;
      break;
    }
    case air::Kind::body_vel: {
      air::BodyVel m;
      if ((ok = air::decode(f, m) == proto::DecodeStatus::ok)) vel_ = m;
      break;
    }
    case air::Kind::alt_track: {
      air::AltTrack m;
      if ((ok = air::decode(f, m) == proto::DecodeStatus::ok)) alt_ = m;
      break;
    }
    case air::Kind::controls: break;
  }
  if (!ok) {
    ++rejected_;
    return true;
  }
  assemble();
  return true;
}

void AirInput::assemble() {
  if (!att_ || !rates_ || !vel_ || !alt_) return;
  const std::uint8_t s = att_->seq;
  if (rates_->seq != s || vel_->seq != s || alt_->seq != s) return;
  in_.phi = att_->phi;
  in_.theta = att_->theta;
  in_.psi = att_->psi;
  in_.p = rates_->p;
  in_.q = rates_->q;
  in_.r = rates_->r;
  in_.u = vel_->u;
  in_.v = vel_->v;
  in_.w = vel_->w;
  in_.h = alt_->h;
  in_.speed = alt_->speed;
  in_.course = alt_->course;
  seq_ = s;
  complete_ = true;
}

bool AirInput::has(std::uint32_t tick) const { return complete_ && seq_ == seq_of(tick); }

// ---------------------------------------------------------------- AutopilotActuator

AutopilotActuator::AutopilotActuator(std::uint8_t id, const fa::AutopilotConfig& cfg, const AirInput& air, hal::CanPort& io)
    : id_(id), air_(air), io_(io) {
  if (ap_.configure(cfg) != fa::ApConfigError::Ok) throw std::invalid_argument("AutopilotActuator: autopilot configuration");
}

hal::ActuatorStatus AutopilotActuator::command(const hal::ActuatorCommand& cmd) noexcept {
  if (!have_pending_ || cmd.tick != pending_tick_) {
    // a new command (not the node's retry of a busy one): one autopilot step
    if (!air_.any()) return hal::ActuatorStatus::not_ready;
    fa::AutopilotInput in = air_.input();
    if (!air_.has(cmd.tick)) ++stale_;
    if (!started_) {
      ap_.reset(in.speed, in.course);
      started_ = true;
    }
    in.v_dot = cmd.mode == hal::ActuatorCommand::Mode::accel_rate ? cmd.v_dot : fx::Accel{};
    in.omega = cmd.omega;
    out_ = ap_.step(in);
    air::Controls c{id_, seq_of(cmd.tick), out_.surface, out_.throttle};
    pending_ = air::encode(c).frame;
    have_pending_ = true;
    pending_tick_ = cmd.tick;
  }
  const hal::CanStatus st = io_.send(pending_);
  switch (st) {
    case hal::CanStatus::ok: ++sent_; return hal::ActuatorStatus::ok;
    case hal::CanStatus::tx_full: return hal::ActuatorStatus::busy;
    case hal::CanStatus::not_ready:
    case hal::CanStatus::bus_off: return hal::ActuatorStatus::not_ready;
    default: return hal::ActuatorStatus::fault;
  }
}

// ---------------------------------------------------------------- UavWorld

struct UavWorld::Impl {
  UavFormationOptions opt;
  std::vector<UavVehicleInit> veh;
  sim::AircraftParams params{};
  AutopilotDesign apd;
  Eigen::Vector3d wind;
  std::vector<sim::AircraftState> x;          // nonlinear plant
  std::vector<sim::LinearAircraft> lin;       // linear plant
  std::vector<sim::Controls> u;
  sim::FormationMetrics metrics;
  std::vector<sim::Vec2> pts;
  UavFormationResult r;
  long trace_stride{0};

  static std::vector<int> leads_of(const std::vector<UavVehicleInit>& v) {
    std::vector<int> l;
    for (const auto& a : v) l.push_back(a.lead);
    return l;
  }
  static std::vector<double> desired_of(const UavFormationOptions& o, const std::vector<UavVehicleInit>& v) {
    const FormationSpec f = uav_spec(o, v);
    std::vector<double> d;
    for (std::size_t i = 0; i < v.size(); ++i) d.push_back(desired_distance(f, i));
    return d;
  }
  Impl(const UavFormationOptions& o)
      : opt(o), veh(uav_vehicles(o)), apd(design_autopilot(params, o.trim_speed, o.trim_altitude, o.rate_hz)),
        wind(o.wind[0], o.wind[1], 0), metrics(leads_of(veh), desired_of(o, veh)), pts(veh.size()) {}

  [[nodiscard]] sim::AircraftState state(std::size_t i) const {
    return opt.plant == AircraftPlant::Nonlinear ? x[i] : lin[i].state();
  }
  void observe(double t) {
    for (std::size_t i = 0; i < veh.size(); ++i) {
      const sim::AircraftState s = state(i);
      pts[i] = sim::Vec2{s(sim::kPn), s(sim::kPe)};
      const double dh = std::fabs(-s(sim::kPd) - opt.trim_altitude);
      r.alt_dev_max = std::max(r.alt_dev_max, dh);
      if (t >= 10) r.alt_dev_after_10s = std::max(r.alt_dev_after_10s, dh);
    }
    metrics.observe(t, pts);
  }
};

UavWorld::UavWorld(const UavFormationOptions& opt) : impl_(std::make_unique<Impl>(opt)) {
  Impl& m = *impl_;
  n_ = m.veh.size();
  if (n_ == 0 || n_ > proto::max_vehicle) throw std::invalid_argument("UavWorld: 1..63 aircraft");
  dt_ = 1.0 / opt.rate_hz;
  steps_ = std::lround(opt.duration * opt.rate_hz);
  m.trace_stride = opt.trace_every > 0 ? std::max(1L, std::lround(opt.trace_every * opt.rate_hz)) : 0;
  for (std::size_t i = 0; i < n_; ++i) {
    const sim::AircraftState x0 = uav_initial_state(opt, m.apd, i);
    if (opt.plant == AircraftPlant::Nonlinear) {
      m.x.push_back(x0);
    } else {
      m.lin.emplace_back(m.apd.trim, m.apd.model);
      m.lin.back().reset(x0);
    }
  }
  m.u.assign(n_, m.apd.trim.u);
  fresh_.assign(n_, false);
  counts_.assign(n_, Counts{});
  m.observe(0);
}

UavWorld::~UavWorld() = default;

void UavWorld::sensor_frames(std::vector<hal::CanFrame>& out) const {
  const Impl& m = *impl_;
  for (std::size_t i = 0; i < n_; ++i) {
    const sim::AircraftState s = m.state(i);
    const AutopilotMeasurement me = measure(s, m.wind);
    const Eigen::Vector3d vn = sim::rotation(s.segment<4>(sim::kE0).normalized()) * s.segment<3>(sim::kU);
    uav_sensor_frames(static_cast<std::uint8_t>(i + 1), tick_, to_fixed(me, 0, 0), s(sim::kPn), s(sim::kPe), vn(0), vn(1),
                      out);
  }
}

bool UavWorld::on_io_frame(const hal::CanFrame& f) {
  const air::ParsedAirId p = air::parse_id(f.id, f.extended);
  if (!p.ok || p.kind != air::Kind::controls || p.vehicle > n_) return false;
  const std::size_t i = p.vehicle - 1u;
  air::Controls c;
  if (air::decode(f, c) != proto::DecodeStatus::ok) {
    ++counts_[i].rejected;
    return false;
  }
  if (c.seq != seq_of(tick_) || fresh_[i]) {
    ++counts_[i].late;  // another period's command, or a second one
    return false;
  }
  fa::AutopilotOutput o;
  o.surface = c.surface;
  o.throttle = c.throttle;
  impl_->u[i] = to_controls(o);
  fresh_[i] = true;
  ++counts_[i].controls_rx;
  return true;
}

void UavWorld::end_period() {
  Impl& m = *impl_;
  const double t = static_cast<double>(tick_) * dt_;
  const double smax = m.apd.limits.surface_max;
  for (std::size_t i = 0; i < n_; ++i) {
    if (!fresh_[i]) ++counts_[i].missed;
    const sim::AircraftState s = m.state(i);
    const AutopilotMeasurement me = measure(s, m.wind);
    const sim::Controls& u = m.u[i];
    const Eigen::Vector4d du = u.vec() - m.apd.trim.u.vec();
    for (int j = 0; j < 4; ++j) {
      auto& d = m.r.max_control_dev[static_cast<std::size_t>(j)];
      d = std::max(d, std::fabs(du(j)));
    }
    if (std::fabs(u.de) >= smax || std::fabs(u.da) >= smax || std::fabs(u.dr) >= smax || u.dt <= 0 || u.dt >= 1) {
      ++m.r.surface_saturated_steps;
    }
    m.r.max_bank = std::max(m.r.max_bank, std::fabs(me.phi));
    m.r.max_rate = std::max({m.r.max_rate, std::fabs(me.p), std::fabs(me.q), std::fabs(me.r)});
    if (m.trace_stride > 0 && static_cast<long>(tick_) % m.trace_stride == 0) {
      UavTraceRow row{};
      row.t = t;
      row.vehicle = static_cast<int>(i);
      row.north = s(sim::kPn);
      row.east = s(sim::kPe);
      row.h = me.h;
      const Eigen::Matrix<double, 10, 1> d = sim::design_perturbation(m.apd.trim, s);
      for (int j = 0; j < 10; ++j) row.dx[static_cast<std::size_t>(j)] = d(j);
      row.phi = me.phi;
      row.theta = me.theta;
      row.psi = me.psi;
      for (int j = 0; j < 4; ++j) row.controls[static_cast<std::size_t>(j)] = u.vec()(j);
      row.v_cmd = row.psi_cmd = row.v_dot = row.omega = std::nan("");
      m.r.trace.push_back(row);
    }
    if (m.opt.plant == AircraftPlant::Nonlinear) {
      m.x[i] = sim::aircraft_step(m.params, m.x[i], u, dt_, 1, m.wind);
    } else {
      m.lin[i].step(u, dt_);
    }
    fresh_[i] = false;
  }
  ++tick_;
  m.observe(static_cast<double>(tick_) * dt_);
}

UavFormationResult UavWorld::result() const {
  UavFormationResult r = impl_->r;
  r.convergence_time = impl_->metrics.convergence_time();
  r.min_separation = impl_->metrics.min_separation();
  r.min_separation_time = impl_->metrics.min_separation_time();
  r.final_worst_relative_error = impl_->metrics.worst_relative_error();
  return r;
}

// ---------------------------------------------------------------- in-process lockstep

UavFormationResult run_uav_lockstep(const UavFormationOptions& opt) {
  UavWorld world(opt);
  const std::size_t n = world.size();
  constexpr std::size_t kPorts = 16;
  if (n + 1 > kPorts) throw std::invalid_argument("run_uav_lockstep: at most 15 aircraft");
  using Bus = hal::fake::FakeBus<kPorts, 256, 1024, 16>;
  auto fbus = std::make_unique<Bus>(1);
  auto iobus = std::make_unique<Bus>(2);
  const AutopilotDesign apd = design_autopilot(sim::AircraftParams{}, opt.trim_speed, opt.trim_altitude, opt.rate_hz);
  const fa::AutopilotConfig apc = make_autopilot_config(apd);
  struct Veh {
    fnode::NodeConfig cfg;
    std::unique_ptr<vehicle::CanSensor> sensor;
    std::unique_ptr<AirInput> air;
    std::unique_ptr<AutopilotActuator> act;
    std::unique_ptr<fnode::VehicleNode> node;
  };
  std::vector<Veh> v(n);
  for (std::size_t i = 0; i < n; ++i) {
    const auto id = static_cast<std::uint8_t>(i + 1);
    v[i].cfg = uav_node_config(opt, i);
    const sim::AircraftState x0 = uav_initial_state(opt, apd, i);
    v[i].sensor = std::make_unique<vehicle::CanSensor>(id, fx::host::to_pos(x0(sim::kPn)), fx::host::to_pos(x0(sim::kPe)));
    v[i].air = std::make_unique<AirInput>(id);
    v[i].act = std::make_unique<AutopilotActuator>(id, apc, *v[i].air, iobus->port(i + 1));
    v[i].node = std::make_unique<fnode::VehicleNode>(v[i].cfg, fbus->port(i + 1), *v[i].sensor, *v[i].act);
    (void)v[i].node->announce();
  }
  // The boot-up STATUS frames: delivered before period 0 and dropped unread, as the
  // vehicle process's lockstep barrier drops every frame before the first SYNC.
  fbus->step();
  for (std::size_t i = 0; i <= n; ++i) {
    hal::CanFrame f;
    while (fbus->port(i).receive(f) != hal::CanStatus::empty) {
    }
  }
  std::vector<hal::CanFrame> frames;
  for (long k = 0; k < world.periods(); ++k) {
    const auto tick = static_cast<std::uint32_t>(k);
    frames.clear();
    world.sensor_frames(frames);
    for (const hal::CanFrame& f : frames) (void)iobus->port(0).send(f);
    iobus->step();
    for (std::size_t i = 0; i < n; ++i) {
      hal::CanFrame f;
      for (;;) {
        const hal::CanStatus st = iobus->port(i + 1).receive(f);
        if (st == hal::CanStatus::empty) break;
        if (st != hal::CanStatus::ok) continue;
        if (v[i].air->on_frame(f)) continue;
        const proto::ParsedId p = proto::parse_id(f.id, f.extended);
        if (p.ok() && p.node == i + 1 && (p.kind == proto::Kind::sensor_pos || p.kind == proto::Kind::sensor_vel)) {
          v[i].sensor->on_frame(f);
        }
      }
      v[i].sensor->bind(tick, static_cast<std::uint64_t>(k) * 10000u, true);
      (void)v[i].node->step(hal::Tick{tick, static_cast<std::uint64_t>(k) * 10000u, 0});
    }
    fbus->step();
    iobus->step();
    hal::CanFrame f;
    for (;;) {
      const hal::CanStatus st = iobus->port(0).receive(f);
      if (st == hal::CanStatus::empty) break;
      if (st == hal::CanStatus::ok) (void)world.on_io_frame(f);
    }
    while (fbus->port(0).receive(f) != hal::CanStatus::empty) {
    }
    world.end_period();
  }
  return world.result();
}

// ---------------------------------------------------------------- Monte Carlo

UavFormationOptions uav_spread(const UavFormationOptions& base, std::uint64_t seed, const UavSpread& spread) {
  UavFormationOptions o = base;
  o.vehicles = uav_vehicles(base);
  o.trace_every = 0;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u01(0, 1);
  constexpr double pi = 3.14159265358979323846;
  for (auto& v : o.vehicles) {
    const double rr = spread.radius * std::sqrt(u01(rng)), a = 2 * pi * u01(rng);
    v.pos_error = {rr * std::cos(a), rr * std::sin(a)};
    v.speed = base.trim_speed + spread.speed * (2 * u01(rng) - 1);
    v.heading = spread.heading_deg * (2 * u01(rng) - 1) * pi / 180.0;
  }
  return o;
}

// ---------------------------------------------------------------- outputs

void write_uav_outputs(const std::string& dir, const std::string& name, const UavFormationOptions& o,
                       const UavFormationResult& r, const std::string& autopilot, bool commands) {
  std::filesystem::create_directories(dir);
  {
    std::ofstream f(std::filesystem::path(dir) / "trace.csv");
    f << "t,vehicle,north,east,h,du,dv,dw,p,q,r,dphi,dtheta,dpsi,dh,phi,theta,psi,de,da,dr,dt,v_cmd,psi_cmd,v_dot,omega\n";
    f.precision(9);
    for (const auto& row : r.trace) {
      f << row.t << ',' << row.vehicle + 1 << ',' << row.north << ',' << row.east << ',' << row.h;
      for (double v : row.dx) f << ',' << v;
      f << ',' << row.phi << ',' << row.theta << ',' << row.psi;
      for (double v : row.controls) f << ',' << v;
      if (commands) {
        f << ',' << row.v_cmd << ',' << row.psi_cmd << ',' << row.v_dot << ',' << row.omega << '\n';
      } else {
        f << ",,,,\n";
      }
    }
    if (!f) throw std::runtime_error("cannot write " + dir + "/trace.csv");
  }
  std::ofstream f(std::filesystem::path(dir) / "summary.json");
  f.precision(6);
  f << "{\n  \"scenario\": \"" << name << "\",\n  \"plant\": \""
    << (o.plant == AircraftPlant::Nonlinear ? "aerosonde" : "aerosonde-linear") << "\",\n"
    << "  \"autopilot\": \"" << autopilot << "\",\n"
    << "  \"duration_s\": " << o.duration << ",\n"
    << "  \"converged\": " << (r.converged() ? "true" : "false") << ",\n"
    << "  \"convergence_time_s\": " << (r.converged() ? std::to_string(*r.convergence_time) : std::string("null")) << ",\n"
    << "  \"min_separation_m\": " << r.min_separation << ",\n"
    << "  \"min_separation_time_s\": " << r.min_separation_time << ",\n"
    << "  \"altitude_band_m\": " << r.alt_dev_max << ",\n"
    << "  \"altitude_band_after_10s_m\": " << r.alt_dev_after_10s << ",\n"
    << "  \"max_deflection_rad\": {\"elevator\": " << r.max_control_dev[0] << ", \"aileron\": " << r.max_control_dev[1]
    << ", \"rudder\": " << r.max_control_dev[2] << ", \"throttle\": " << r.max_control_dev[3] << "},\n"
    << "  \"max_bank_rad\": " << r.max_bank << ",\n"
    << "  \"max_body_rate_rad_s\": " << r.max_rate << ",\n"
    << "  \"accel_limited_steps\": " << r.accel_limited_steps << ",\n"
    << "  \"omega_limited_steps\": " << r.omega_limited_steps << ",\n"
    << "  \"control_saturated_steps\": " << r.surface_saturated_steps << ",\n"
    << "  \"final_worst_relative_error\": " << r.final_worst_relative_error << "\n}\n";
  if (!f) throw std::runtime_error("cannot write " + dir + "/summary.json");
}

}  // namespace design
