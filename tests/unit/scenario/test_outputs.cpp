// trace.csv and summary.json writers on synthetic runs whose metrics are known exactly.
#include <CppUTest/TestHarness.h>

#include <unistd.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>

#include "scenario/scenario.hpp"
#include "sim/outputs.hpp"

namespace {

const char* const kTwo = R"(name = "two"
[sim]
duration = 2.0
control_rate_hz = 10
[law]
case = 1
kp = 1.0
kv = 1.0
[limits]
a_max = 1.2
omega_max_deg = 90
[[vehicles]]
id = 1
lead = "reference"
slot = [0.0, 0.0]
initial = { x = 0.0, y = 0.0, psi_deg = 0.0, v = 0.5 }
[[vehicles]]
id = 7
lead = 1
slot = [-0.3, 0.4]
initial = { x = -0.3, y = 0.4, psi_deg = 0.0, v = 0.5 }
)";

std::string temp_path(const char* name) { return "/tmp/formation-test-" + std::to_string(getpid()) + "-" + name; }

std::string slurp(const std::string& p) {
  std::ifstream in(p);
  std::ostringstream o;
  o << in.rdbuf();
  return o.str();
}

/// V1 on the reference; V7 at distance 0.5 (its desired one) from t >= 1, at 0.8 before.
void synthetic(double t, const scenario::Scenario& s, std::vector<sim::UnicycleState>& st) {
  const auto p = s.reference.position(t);
  st[0] = {p.x, p.y, 0, 0.5};
  const double scale = t < 1.0 - 1e-9 ? 0.8 / 0.5 : 1.0;
  st[1] = {p.x - 0.3 * scale, p.y + 0.4 * scale, 0, 0.5};
}

}  // namespace

TEST_GROUP(Outputs){};

TEST(Outputs, SummaryHasThePapersConvergenceTimeAndMinimumSeparation) {
  const auto s = scenario::load_string(kTwo, "two.toml");
  sim::RunSummary sum(s);
  std::vector<sim::UnicycleState> st(2);
  std::vector<sim::UnicycleInput> u(2);
  for (int k = 0; k <= 20; ++k) {
    const double t = k * 0.1;
    synthetic(t, s, st);
    u[0] = {0.1 * k, -0.05 * k};
    u[1] = {-0.3, 0.2};
    sum.observe(t, st, u, {true, true});
  }
  sum.frames(1).actuator_rx = 21;
  sum.frames(1).rejected = 2;
  sum.set_end(2.0, "duration");
  CHECK(sum.convergence_time().has_value());
  DOUBLES_EQUAL(1.0, *sum.convergence_time(), 1e-12);
  DOUBLES_EQUAL(0.5, sum.min_separation(), 1e-12);
  DOUBLES_EQUAL(2.0, sum.max_abs_vdot(), 1e-12);
  DOUBLES_EQUAL(1.0, sum.max_abs_omega(), 1e-12);
  const std::string j = sum.json();
  CHECK(j.find("\"converged\": true") != std::string::npos);
  CHECK(j.find("\"convergence_time\": 1,") != std::string::npos);
  CHECK(j.find("\"min_separation\": 0.5,") != std::string::npos);
  CHECK(j.find("\"max_abs_vdot_cmd\": 2,") != std::string::npos);
  CHECK(j.find("\"id\": 7, \"lead\": 1, \"desired_separation\": 0.5") != std::string::npos);
  CHECK(j.find("\"actuator_rx\": 21") != std::string::npos);
  CHECK(j.find("\"rejected\": 2") != std::string::npos);
  CHECK(j.find("\"final_slot_error\": [0, 0]") != std::string::npos);
  const std::string path = temp_path("summary.json");
  sum.write(path);
  STRCMP_EQUAL(j.c_str(), slurp(path).c_str());
  std::remove(path.c_str());
}

TEST(Outputs, NotConvergedWhenTheLastSampleIsOutsideTheBand) {
  const auto s = scenario::load_string(kTwo, "two.toml");
  sim::RunSummary sum(s);
  std::vector<sim::UnicycleState> st(2);
  std::vector<sim::UnicycleInput> u(2);
  for (int k = 0; k <= 20; ++k) {
    synthetic(k < 20 ? 1.5 : 0.5, s, st);  // inside the band, then out at the end
    sum.observe(k * 0.1, st, u, {true, true});
  }
  CHECK(!sum.convergence_time().has_value());
  CHECK(sum.json().find("\"convergence_time\": null") != std::string::npos);
}

TEST(Outputs, DeadVehiclesCommandsAreNotCounted) {
  const auto s = scenario::load_string(kTwo, "two.toml");
  sim::RunSummary sum(s);
  std::vector<sim::UnicycleState> st(2);
  synthetic(1.0, s, st);
  sum.observe(0, st, {{0.1, 0.1}, {9.0, 9.0}}, {true, false});
  sum.set_died(1, 0.0, "killed by fault");
  DOUBLES_EQUAL(0.1, sum.max_abs_vdot(), 0);
  CHECK(sum.json().find("\"died_at\": 0, \"died_reason\": \"killed by fault\"") != std::string::npos);
}

TEST(Outputs, TraceRowsCarryStateCommandsAndSpacing) {
  const auto s = scenario::load_string(kTwo, "two.toml");
  const std::string path = temp_path("trace.csv");
  {
    sim::TraceWriter w(path, s);
    std::vector<sim::UnicycleState> st(2);
    synthetic(0.5, s, st);
    std::vector<sim::TraceRow> rows(2);
    rows[0] = {0.5, 1, st[0], {0.25, -0.5}, 0, 0, true, false, true};
    rows[1] = {0.5, 7, st[1], {1.0, 0.125}, 0, 0, false, true, false};
    w.write_period(rows);
  }
  std::istringstream in(slurp(path));
  std::string header, r1, r2, extra;
  std::getline(in, header);
  std::getline(in, r1);
  std::getline(in, r2);
  CHECK(!std::getline(in, extra));
  STRCMP_EQUAL(sim::TraceWriter::header(), header.c_str());
  // V1 sits on the reference: slot error 0, distance to the reference 0.
  STRCMP_EQUAL("0.500000,1,0.375,0,0,0.5,0.25,-0.5,0.375,0,0,0,0,0,0,0,1,0,1", r1.c_str());
  // V7 is 0.8 from V1 (desired 0.5): slot error (-0.18, 0.24), spacing error 0.3.
  std::vector<std::string> f;
  std::stringstream ss(r2);
  for (std::string c; std::getline(ss, c, ',');) f.push_back(c);
  LONGS_EQUAL(19, f.size());
  STRCMP_EQUAL("7", f[1].c_str());
  DOUBLES_EQUAL(1.0, std::stod(f[6]), 0);
  DOUBLES_EQUAL(0.125, std::stod(f[7]), 0);
  DOUBLES_EQUAL(-0.18, std::stod(f[10]), 1e-9);
  DOUBLES_EQUAL(0.24, std::stod(f[11]), 1e-9);
  DOUBLES_EQUAL(0.8, std::stod(f[12]), 1e-9);
  DOUBLES_EQUAL(0.3, std::stod(f[13]), 1e-9);
  STRCMP_EQUAL("0", f[16].c_str());  // dead
  STRCMP_EQUAL("1", f[17].c_str());  // saturated
  STRCMP_EQUAL("0", f[18].c_str());  // stale command
  std::remove(path.c_str());
}
