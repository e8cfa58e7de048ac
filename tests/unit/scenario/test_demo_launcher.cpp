// formation-demo as a whole with stand-in world and vehicle commands (shell scripts):
// exit statuses, messages, nothing started for a bad scenario, nothing left running.
// --no-can skips the CAN set-up, which the stand-ins do not need.
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include <CppUTest/TestHarness.h>

namespace {

namespace fs = std::filesystem;

const std::string kDir = "/tmp/formation-demo-test-" + std::to_string(getpid());

std::string slurp(const std::string& p) {
  std::ifstream in(p);
  std::ostringstream o;
  o << in.rdbuf();
  return o.str();
}

void write(const std::string& p, const std::string& text) {
  std::ofstream(p) << text;
}

struct Run {
  int status{-1};  // exit status
  std::string out, err;
};

/// Starts formation-demo with `args`; `during` (if any) runs in the parent while it runs.
Run demo(const std::vector<std::string>& args, const std::function<void(pid_t)>& during = {}) {
  const std::string o = kDir + "/stdout", e = kDir + "/stderr";
  const pid_t pid = fork();
  if (pid == 0) {
    const int fo = open(o.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int fe = open(e.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(fo, 1);
    dup2(fe, 2);
    std::vector<std::string> a{FORMATION_DEMO_BIN};
    a.insert(a.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (auto& s : a) argv.push_back(s.data());
    argv.push_back(nullptr);
    execv(argv[0], argv.data());
    _exit(127);
  }
  if (during) during(pid);
  int st = 0;
  waitpid(pid, &st, 0);
  Run r;
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
  r.out = slurp(o);
  r.err = slurp(e);
  return r;
}

const char* const kScenario = R"(name = "standin"
[sim]
duration = 2.0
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
id = 3
lead = 1
slot = [-0.1, 0.1]
initial = { x = -0.1, y = 0.1, psi_deg = 0.0, v = 0.5 }
)";

// Stand-ins: record their pid, the vehicle one then sleeps (or exits with $VEH<id>_RC);
// the world reports progress on fd 3 and exits with $WORLD_RC after $WORLD_SLEEP s.
const char* const kVehicle = R"(echo $$ > "$2/vehicle-$1.pid"
eval rc=\$VEH$1_RC
if [ -n "$rc" ]; then exit "$rc"; fi
exec sleep 100
)";
const char* const kWorld = R"(echo $$ > "$1/world.pid"
echo started > "$1/world.started"
echo "t=0.50" >&3
sleep "${WORLD_SLEEP:-0.3}"
echo "t=2.00" >&3
echo "result: stand-in world done" >&3
exit "${WORLD_RC:-0}"
)";

std::vector<std::string> base(const std::string& scenario, const std::string& out) {
  return {scenario, "--out", out, "--no-can", "--no-plots",
          "--world-cmd", "/bin/sh " + kDir + "/world.sh {out}",
          "--vehicle-cmd", "/bin/sh " + kDir + "/vehicle.sh {id} {out}"};
}

pid_t pid_in(const std::string& path) {
  std::ifstream in(path);
  long v = -1;
  in >> v;
  return static_cast<pid_t>(v);
}

bool dead(pid_t pid) {
  if (kill(pid, 0) != 0 && errno == ESRCH) return true;
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string s;
  std::getline(in, s);
  const auto p = s.rfind(')');
  return p != std::string::npos && p + 2 < s.size() && s[p + 2] == 'Z';
}

bool all_dead(const std::string& out) {
  for (const char* f : {"/world.pid", "/vehicle-1.pid", "/vehicle-3.pid"}) {
    if (!fs::exists(out + f)) continue;
    const pid_t p = pid_in(out + f);
    bool ok = dead(p);
    for (int i = 0; i < 300 && !ok; ++i) {
      usleep(10000);
      ok = dead(p);
    }
    if (!ok) return false;
  }
  return true;
}

}  // namespace

TEST_GROUP(DemoLauncher) {
  std::string scenario, out;
  void setup() override {
    fs::remove_all(kDir);
    fs::create_directories(kDir);
    scenario = kDir + "/standin.toml";
    out = kDir + "/out";
    write(scenario, kScenario);
    write(kDir + "/vehicle.sh", kVehicle);
    write(kDir + "/world.sh", kWorld);
    for (const char* v : {"WORLD_RC", "WORLD_SLEEP", "VEH1_RC", "VEH3_RC"}) unsetenv(v);
  }
  void teardown() override { fs::remove_all(kDir); }
};

TEST(DemoLauncher, WorldConvergedIsExitZeroWithOutputsAndLogs) {
  const Run r = demo(base(scenario, out));
  LONGS_EQUAL(0, r.status);
  CHECK(r.out.find("stand-in world done") != std::string::npos);
  CHECK(r.out.find("converged") != std::string::npos);
  CHECK(fs::exists(out + "/logs/world.log"));
  CHECK(fs::exists(out + "/logs/vehicle-1.log"));
  CHECK(fs::exists(out + "/scenario.toml"));
  CHECK(all_dead(out));
}

TEST(DemoLauncher, WorldNotConvergedIsExitOne) {
  setenv("WORLD_RC", "1", 1);
  const Run r = demo(base(scenario, out));
  LONGS_EQUAL(1, r.status);
  CHECK(r.out.find("did NOT converge") != std::string::npos);
  CHECK(all_dead(out));
}

TEST(DemoLauncher, AVehicleDyingIsExitTwoAndNamed) {
  setenv("VEH3_RC", "7", 1);
  setenv("WORLD_SLEEP", "100", 1);
  const Run r = demo(base(scenario, out));
  LONGS_EQUAL(2, r.status);
  CHECK(r.err.find("vehicle 3 died unexpectedly (exited with status 7)") != std::string::npos);
  CHECK(all_dead(out));
}

TEST(DemoLauncher, AWorldCrashIsExitTwo) {
  setenv("WORLD_RC", "9", 1);
  const Run r = demo(base(scenario, out));
  LONGS_EQUAL(2, r.status);
  CHECK(r.err.find("the world process exited with status 9") != std::string::npos);
  CHECK(all_dead(out));
}

TEST(DemoLauncher, ABadScenarioStartsNothing) {
  write(scenario, std::string(kScenario) + "speed = 3\n");
  const Run r = demo(base(scenario, out));
  LONGS_EQUAL(3, r.status);
  CHECK(r.err.find(scenario + ":21:1: vehicles[1].speed: unknown key") != std::string::npos);
  CHECK(!fs::exists(out + "/world.started"));
  CHECK(!fs::exists(out));
}

TEST(DemoLauncher, SigtermIsExit143AndLeavesNoProcess) {
  setenv("WORLD_SLEEP", "100", 1);
  const Run r = demo(base(scenario, out), [&](pid_t pid) {
    for (int i = 0; i < 1000 && !(fs::exists(out + "/world.pid") && fs::exists(out + "/vehicle-1.pid") &&
                                  fs::exists(out + "/vehicle-3.pid"));
         ++i) {
      usleep(10000);
    }
    kill(pid, SIGTERM);
  });
  LONGS_EQUAL(128 + SIGTERM, r.status);
  CHECK(r.err.find("interrupted by TERM") != std::string::npos);
  CHECK(all_dead(out));
}

TEST(DemoLauncher, TimeoutIsExit124) {
  setenv("WORLD_SLEEP", "100", 1);
  auto args = base(scenario, out);
  args.insert(args.end(), {"--timeout", "0.5"});
  const Run r = demo(args);
  LONGS_EQUAL(124, r.status);
  CHECK(all_dead(out));
}

TEST(DemoLauncher, AMissingProgramIsExitFour) {
  auto args = base(scenario, out);
  args[6] = "/nonexistent/formation-world {scenario}";
  const Run r = demo(args);
  LONGS_EQUAL(4, r.status);
  CHECK(r.err.find("/nonexistent/formation-world is not an executable") != std::string::npos);
}
