// The UAV formation in one process: see uav_formation.hpp and docs/uav.md.
#include "design/uav_formation.hpp"

#include <cmath>
#include <memory>
#include <stdexcept>

#include "autopilot/autopilot.hpp"
#include "fixed/host_convert.hpp"
#include "world/metrics.hpp"
#include "world/trim.hpp"

namespace design {

std::vector<UavVehicleInit> paper_uav_vehicles(double sep, double speed) {
  // "the vehicles converge to the desired formation from a more widespread initial
  // configuration" (Sec. VI.B): each trailing vehicle starts 20-40 % of the spacing
  // off its slot, outward and behind, at +-2 m/s and a few degrees of heading.
  const double k = sep / 100.0;
  constexpr double deg = 3.14159265358979323846 / 180.0;
  return {
      UavVehicleInit{-1, {0, 0}, {10 * k, 5 * k}, speed, 0.0, 0},
      UavVehicleInit{0, {-sep, sep}, {-30 * k, 25 * k}, speed - 2, 5 * deg, 0},
      UavVehicleInit{1, {-2 * sep, 2 * sep}, {-40 * k, 35 * k}, speed + 2, -5 * deg, 0},
      UavVehicleInit{0, {-sep, -sep}, {25 * k, -30 * k}, speed + 1.5, -4 * deg, 0},
      UavVehicleInit{3, {-2 * sep, -2 * sep}, {-35 * k, -40 * k}, speed - 1.5, 3 * deg, 0},
  };
}

namespace {

struct Plant {
  virtual ~Plant() = default;
  virtual void step(const sim::Controls& u, double dt) = 0;
  [[nodiscard]] virtual sim::AircraftState state() const = 0;
};

struct NonlinearPlant final : Plant {
  sim::AircraftParams p;
  sim::AircraftState x;
  Eigen::Vector3d wind;
  NonlinearPlant(const sim::AircraftParams& pp, const sim::AircraftState& x0, const Eigen::Vector3d& w)
      : p(pp), x(x0), wind(w) {}
  void step(const sim::Controls& u, double dt) override { x = sim::aircraft_step(p, x, u, dt, 1, wind); }
  [[nodiscard]] sim::AircraftState state() const override { return x; }
};

struct LinearPlant final : Plant {
  sim::LinearAircraft lin;
  LinearPlant(const sim::Trim& t, const sim::DesignModel& m, const sim::AircraftState& x0) : lin(t, m) { lin.reset(x0); }
  void step(const sim::Controls& u, double dt) override { lin.step(u, dt); }
  [[nodiscard]] sim::AircraftState state() const override { return lin.state(); }
};

}  // namespace

UavFormationResult run_uav_formation(const UavFormationOptions& opt) {
  const std::vector<UavVehicleInit> veh = opt.vehicles.empty() ? paper_uav_vehicles(100, opt.trim_speed) : opt.vehicles;
  const std::size_t n = veh.size();
  if (n == 0) throw std::invalid_argument("run_uav_formation: no vehicles");
  const sim::AircraftParams params{};
  const AutopilotDesign apd = design_autopilot(params, opt.trim_speed, opt.trim_altitude, opt.rate_hz);
  const fa::AutopilotConfig apc = make_autopilot_config(apd);
  const double dt = 1.0 / opt.rate_hz;
  const Eigen::Vector3d wind{opt.wind[0], opt.wind[1], 0};

  FormationSpec f;
  f.reference = ReferenceParams{{0, 0}, {opt.trim_speed, 0}, {0, 0}};
  for (std::size_t i = 0; i < n; ++i) f.vehicles.push_back(VehicleSpec{"V" + std::to_string(i + 1), veh[i].lead, veh[i].slot});
  PhysicalParams base;
  base.rate_hz = opt.rate_hz;
  base.law = fc::Law::LeaderFollower;
  base.rate_source = fc::RateSource::Measured;
  base.lf = case_gains(4, opt.K, opt.V, opt.lead_weight);
  base.transform = TransformParams{opt.a_max, opt.omega_max, opt.v_min, 0};
  const std::vector<PhysicalParams> params_v = formation_params(f, base);
  const fc::ReferenceConfig reference = make_reference(f.reference, static_cast<unsigned>(std::lround(opt.rate_hz)));

  std::vector<std::unique_ptr<Plant>> plant(n);
  std::vector<fc::VehicleController> ctl(n);
  std::vector<fa::Autopilot> ap(n);
  std::vector<AutopilotDouble> apd_v(n, AutopilotDouble(apd));
  std::vector<fc::SlotTrajectory> slots(n);
  std::vector<fc::Deviation> published(n), next(n);
  std::vector<int> leads(n);
  std::vector<double> desired(n);
  const sim::EulerState te = sim::to_euler(apd.trim.x);
  for (std::size_t i = 0; i < n; ++i) {
    const UavVehicleInit& v = veh[i];
    leads[i] = v.lead;
    desired[i] = desired_distance(f, i);
    sim::EulerState xe = te;
    xe(sim::ePn) = v.slot[0] + v.pos_error[0];
    xe(sim::ePe) = v.slot[1] + v.pos_error[1];
    xe(sim::ePd) = -(opt.trim_altitude + v.alt_error);
    xe(sim::eU) *= v.speed / opt.trim_speed;
    xe(sim::eW) *= v.speed / opt.trim_speed;
    xe(sim::ePsi) = v.heading;
    sim::AircraftState x0 = sim::from_euler(xe);
    // with a wind, the body velocity is the air-relative one plus the wind
    x0.segment<3>(sim::kU) += sim::rotation(x0.segment<4>(sim::kE0)).transpose() * wind;
    if (opt.plant == AircraftPlant::Nonlinear) {
      plant[i] = std::make_unique<NonlinearPlant>(params, x0, wind);
    } else {
      plant[i] = std::make_unique<LinearPlant>(apd.trim, apd.model, x0);
    }
    const AutopilotMeasurement m = measure(plant[i]->state(), wind);
    PhysicalParams p = params_v[i];
    p.transform.heading0 = m.course;
    const fc::ControllerConfig cfg = make_controller_config(p);
    if (ctl[i].configure(cfg, fc::ControllerInit{}) != fc::ConfigError::Ok) {
      throw std::invalid_argument("run_uav_formation: controller configuration");
    }
    if (slots[i].configure(reference, cfg.ref_offset) != fc::ReferenceError::Ok) {
      throw std::invalid_argument("run_uav_formation: reference");
    }
    if (ap[i].configure(apc) != fa::ApConfigError::Ok) throw std::invalid_argument("run_uav_formation: autopilot");
    ap[i].reset(fx::host::to_q<16>(m.speed), fx::host::to_q<29>(m.course));
    apd_v[i].reset(m.speed, m.course);
    const sim::AircraftState s = plant[i]->state();
    const Eigen::Vector3d vn = sim::rotation(s.segment<4>(sim::kE0).normalized()) * s.segment<3>(sim::kU);
    const fc::SlotSample s0 = slots[i].closed_form(0);
    published[i] = fc::Deviation{fx::delta<16>(fx::host::to_pos(s(sim::kPn)), s0.axis[0].p),
                                 fx::delta<16>(fx::host::to_pos(s(sim::kPe)), s0.axis[1].p),
                                 fx::host::to_q<16>(vn(0)) - s0.axis[0].v, fx::host::to_q<16>(vn(1)) - s0.axis[1].v};
  }

  sim::FormationMetrics metrics(leads, desired);
  std::vector<sim::Vec2> pts(n);
  UavFormationResult r;
  auto observe = [&](double t) {
    for (std::size_t i = 0; i < n; ++i) {
      const sim::AircraftState s = plant[i]->state();
      pts[i] = sim::Vec2{s(sim::kPn), s(sim::kPe)};
      const double dh = std::fabs(-s(sim::kPd) - opt.trim_altitude);
      r.alt_dev_max = std::max(r.alt_dev_max, dh);
      if (t >= 10) r.alt_dev_after_10s = std::max(r.alt_dev_after_10s, dh);
    }
    metrics.observe(t, pts);
  };
  observe(0);
  const fx::Coef period = make_controller_config(params_v[0]).period;
  const long steps = std::lround(opt.duration * opt.rate_hz);
  const long trace_stride = opt.trace_every > 0 ? std::max(1L, std::lround(opt.trace_every * opt.rate_hz)) : 0;
  for (long k = 0; k < steps; ++k) {
    const auto tick = static_cast<std::uint32_t>(k);
    const double t = static_cast<double>(k) * dt;
    for (std::size_t i = 0; i < n; ++i) {
      const sim::AircraftState s = plant[i]->state();
      const AutopilotMeasurement m = measure(s, wind);
      const Eigen::Vector3d vn = sim::rotation(s.segment<4>(sim::kE0).normalized()) * s.segment<3>(sim::kU);
      fc::ControllerInput in;
      in.tick = tick;
      in.slot = slots[i].sample(tick);
      in.x = fx::host::to_pos(s(sim::kPn));
      in.y = fx::host::to_pos(s(sim::kPe));
      in.vx = fx::host::to_q<16>(vn(0));
      in.vy = fx::host::to_q<16>(vn(1));
      if (leads[i] >= 0) in.lead = fc::extrapolate(published[static_cast<std::size_t>(leads[i])], k == 0 ? 0u : 1u, period);
      const fc::ControllerOutput out = ctl[i].step(in);
      next[i] = out.publish;
      if (out.flags & fc::kAccelLimited) ++r.accel_limited_steps;
      if (out.flags & fc::kOmegaLimited) ++r.omega_limited_steps;
      const double vdot = fx::host::to_double(out.v_dot), om = fx::host::to_double(out.omega);
      sim::Controls u;
      double v_cmd = 0, psi_cmd = 0;
      if (opt.double_autopilot) {
        u = apd_v[i].step(from_fixed(to_fixed(m, vdot, om)), vdot, om);
        v_cmd = apd_v[i].v_cmd();
        psi_cmd = apd_v[i].psi_cmd();
        if (apd_v[i].saturated()) ++r.surface_saturated_steps;
      } else {
        const fa::AutopilotOutput o = ap[i].step(to_fixed(m, vdot, om));
        u = to_controls(o);
        v_cmd = fx::host::to_double(o.v_cmd);
        psi_cmd = fx::host::to_double(o.psi_cmd);
        if (o.flags & 0xF) ++r.surface_saturated_steps;
      }
      const Eigen::Vector4d du = u.vec() - apd.trim.u.vec();
      for (int j = 0; j < 4; ++j) {
        r.max_control_dev[static_cast<std::size_t>(j)] = std::max(r.max_control_dev[static_cast<std::size_t>(j)], std::fabs(du(j)));
      }
      r.max_bank = std::max(r.max_bank, std::fabs(m.phi));
      r.max_rate = std::max({r.max_rate, std::fabs(m.p), std::fabs(m.q), std::fabs(m.r)});
      if (trace_stride > 0 && k % trace_stride == 0) {
        UavTraceRow row{};
        row.t = t;
        row.vehicle = static_cast<int>(i);
        row.north = s(sim::kPn);
        row.east = s(sim::kPe);
        row.h = m.h;
        const Eigen::Matrix<double, 10, 1> d = sim::design_perturbation(apd.trim, s);
        for (int j = 0; j < 10; ++j) row.dx[static_cast<std::size_t>(j)] = d(j);
        row.phi = m.phi;
        row.theta = m.theta;
        row.psi = m.psi;
        for (int j = 0; j < 4; ++j) row.controls[static_cast<std::size_t>(j)] = u.vec()(j);
        row.v_cmd = v_cmd;
        row.psi_cmd = psi_cmd;
        row.v_dot = vdot;
        row.omega = om;
        r.trace.push_back(row);
      }
      plant[i]->step(u, dt);
    }
    published = next;
    observe(static_cast<double>(k + 1) * dt);
  }
  r.convergence_time = metrics.convergence_time();
  r.min_separation = metrics.min_separation();
  r.min_separation_time = metrics.min_separation_time();
  r.final_worst_relative_error = metrics.worst_relative_error();
  return r;
}

UavFormationOptions uav_options(const scenario::UavScenario& s) {
  UavFormationOptions o;
  o.plant = s.linear ? AircraftPlant::Linear : AircraftPlant::Nonlinear;
  o.duration = s.duration;
  o.rate_hz = s.rate_hz;
  o.trim_speed = s.trim_speed;
  o.trim_altitude = s.trim_altitude;
  o.wind = {s.wind.x, s.wind.y};
  o.K = s.K;
  o.V = s.V;
  o.lead_weight = s.lead_weight;
  o.a_max = s.a_max;
  o.omega_max = s.omega_max_deg * 3.14159265358979323846 / 180.0;
  o.v_min = s.v_min;
  for (const scenario::UavVehicle& v : s.vehicles) {
    UavVehicleInit i;
    i.lead = v.lead ? static_cast<int>(*s.index_of(*v.lead)) : -1;
    i.slot = {v.slot.x, v.slot.y};
    i.pos_error = {v.pos_error.x, v.pos_error.y};
    i.speed = v.speed;
    i.heading = v.heading;
    i.alt_error = v.alt_error;
    o.vehicles.push_back(i);
  }
  return o;
}

}  // namespace design
