// formation-uav: the paper's UAV case (Sec. VI.B) in one process: five Aerosonde
// aircraft, each with the firmware formation controller and the firmware NZSP autopilot
// (host_sim/design/uav_formation.hpp). Writes trace.csv and summary.json into --out;
// host_sim/tools/plot_uav.py draws Figs. 8-13 from them (docs/uav.md).
//   formation-uav [--scenario host_sim/scenarios/uav-formation.toml] [--out DIR] [--plant aerosonde|aerosonde-linear]
#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "design/uav_formation.hpp"
#include "scenario/scenario.hpp"

int main(int argc, char** argv) {
  CLI::App app{"Five Aerosonde aircraft in formation: formation law + NZSP autopilot (firmware), one process"};
  std::string scen, out = "uav-out", plant;
  double duration = -1;
  bool dbl = false;
  app.add_option("--scenario", scen, "UAV scenario (plant = \"aerosonde\" | \"aerosonde-linear\")");
  app.add_option("--out", out, "output directory");
  app.add_option("--plant", plant, "override the scenario's plant")->check(CLI::IsMember({"aerosonde", "aerosonde-linear"}));
  app.add_option("--duration", duration, "override the duration (s)");
  app.add_flag("--double-autopilot", dbl, "fly the double-precision autopilot instead of the firmware one");
  CLI11_PARSE(app, argc, argv);

  design::UavFormationOptions o;
  std::string name = "uav-formation";
  try {
    if (!scen.empty()) {
      const scenario::UavScenario s = scenario::load_uav_file(scen);
      o = design::uav_options(s);
      name = s.name;
    }
  } catch (const scenario::ScenarioError& e) {
    std::cerr << e.what() << "\n";
    return 2;
  }
  if (plant == "aerosonde") o.plant = design::AircraftPlant::Nonlinear;
  if (plant == "aerosonde-linear") o.plant = design::AircraftPlant::Linear;
  if (duration > 0) o.duration = duration;
  o.double_autopilot = dbl;
  const design::UavFormationResult r = design::run_uav_formation(o);

  std::filesystem::create_directories(out);
  {
    std::ofstream f(std::filesystem::path(out) / "trace.csv");
    f << "t,vehicle,north,east,h,du,dv,dw,p,q,r,dphi,dtheta,dpsi,dh,phi,theta,psi,de,da,dr,dt,v_cmd,psi_cmd,v_dot,omega\n";
    f.precision(9);
    for (const auto& row : r.trace) {
      f << row.t << ',' << row.vehicle + 1 << ',' << row.north << ',' << row.east << ',' << row.h;
      for (double v : row.dx) f << ',' << v;
      f << ',' << row.phi << ',' << row.theta << ',' << row.psi;
      for (double v : row.controls) f << ',' << v;
      f << ',' << row.v_cmd << ',' << row.psi_cmd << ',' << row.v_dot << ',' << row.omega << '\n';
    }
  }
  {
    std::ofstream f(std::filesystem::path(out) / "summary.json");
    f.precision(6);
    f << "{\n  \"scenario\": \"" << name << "\",\n  \"plant\": \""
      << (o.plant == design::AircraftPlant::Nonlinear ? "aerosonde" : "aerosonde-linear") << "\",\n"
      << "  \"autopilot\": \"" << (dbl ? "double" : "fixed") << "\",\n"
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
  }
  std::printf("%s: converged %s at %.1f s, min separation %.1f m at %.1f s, altitude band +-%.3f m (+-%.3f m after 10 s), "
              "max |de| %.3f |da| %.3f |dr| %.3f |dt| %.3f, bank %.1f deg\n",
              name.c_str(), r.converged() ? "yes" : "NO", r.converged() ? *r.convergence_time : -1.0, r.min_separation,
              r.min_separation_time, r.alt_dev_max, r.alt_dev_after_10s, r.max_control_dev[0], r.max_control_dev[1],
              r.max_control_dev[2], r.max_control_dev[3], r.max_bank * 57.29577951308232);
  return 0;
}
