// [security] of a scenario (docs/security.md): the key inline or from a key file, the
// switch, and every bad value named by file, line, column and key.
#include <CppUTest/TestHarness.h>

#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <string>

#include "scenario/scenario.hpp"

namespace {

const std::string kBody =
    "name = \"t\"\n[sim]\nduration = 1.0\n[law]\ncase = 1\nkp = 2.0\nkv = 3.0\n[limits]\na_max = 1.2\n"
    "omega_max_deg = 90\n[[vehicles]]\nid = 1\nlead = \"reference\"\nslot = [0.0, 0.0]\n"
    "initial = { x = 0.0, y = 0.0, psi_deg = 0.0, v = 0.5 }\n";

std::string error_of(const std::string& text, const std::string& file = "s.toml") {
  try {
    (void)scenario::load_string(text, file);
  } catch (const scenario::ScenarioError& e) {
    return e.what();
  }
  return "no error";
}

}  // namespace

TEST_GROUP(ScenarioSecurity){};

TEST(ScenarioSecurity, AbsentTableIsOffAndTheInlineKeyIsRead) {
  CHECK_FALSE(scenario::load_string(kBody, "s.toml").security.auth);
  const auto s = scenario::load_string(kBody + "[security]\nkey = \"000102030405060708090a0b0c0d0e0F\"\nsession = 7\n", "s.toml");
  CHECK_TRUE(s.security.auth);  // on by default once the table is there
  CHECK_EQUAL(7, s.security.session);
  for (int i = 0; i < 16; ++i) CHECK_EQUAL(i, s.security.key[static_cast<std::size_t>(i)]);
  CHECK_FALSE(scenario::load_string(kBody + "[security]\nauth = false\n", "s.toml").security.auth);
}

TEST(ScenarioSecurity, KeyFileRelativeToTheScenario) {
  const std::string dir = "/tmp";
  const std::string key = dir + "/formation-test-" + std::to_string(::getpid()) + ".key";
  {
    std::ofstream k(key);
    k << "# a comment\nffeeddccbbaa99887766554433221100  # trailing comment\n";
  }
  const std::string name = key.substr(dir.size() + 1);
  const auto s = scenario::load_string(kBody + "[security]\nkey_file = \"" + name + "\"\n", dir + "/s.toml");
  CHECK_EQUAL(0xff, s.security.key[0]);
  CHECK_EQUAL(0x00, s.security.key[15]);
  STRCMP_EQUAL(key.c_str(), s.security.key_source.c_str());
  std::remove(key.c_str());
}

TEST(ScenarioSecurity, BadValuesNameFileLineAndKey) {
  STRCMP_CONTAINS("s.toml:16:1: security.key: required key is missing", error_of(kBody + "[security]\nauth = true\n").c_str());
  STRCMP_CONTAINS("s.toml:17:7: security.key: inline key: a key is 32 hex digits (128 bits), got 31",
                  error_of(kBody + "[security]\nkey = \"000102030405060708090a0b0c0d0e0\"\n").c_str());
  STRCMP_CONTAINS("security.key: inline key: not a hex digit: 'g'",
                  error_of(kBody + "[security]\nkey = \"g00102030405060708090a0b0c0d0e0f\"\n").c_str());
  STRCMP_CONTAINS("s.toml:17:12: security.key_file: cannot read key file",
                  error_of(kBody + "[security]\nkey_file = \"/nonexistent/k.key\"\n").c_str());
  STRCMP_CONTAINS("security.key_file: give either key or key_file, not both",
                  error_of(kBody + "[security]\nkey = \"000102030405060708090a0b0c0d0e0f\"\nkey_file = \"k\"\n").c_str());
  STRCMP_CONTAINS("s.toml:17:11: security.session: must be in [0, 255], got 256",
                  error_of(kBody + "[security]\nsession = 256\nauth = false\n").c_str());
  STRCMP_CONTAINS("security.autth", error_of(kBody + "[security]\nauth = false\nautth = 1\n").c_str());
}

TEST(ScenarioSecurity, EveryShippedFormationScenarioHasAuthenticationOn) {
  for (const char* f : {"default", "paper-case4-measured", "paper-rate-free", "fault-kill-v2", "fault-lossy-bus",
                        "bench-5", "bench-32", "accuracy-1000tu", "paper-case1-measured", "paper-case4-realtime"}) {
    const auto s = scenario::load_file(std::string(FORMATION_SCENARIO_DIR) + "/" + f + ".toml");
    CHECK_TRUE_TEXT(s.security.auth, f);
    CHECK_TRUE_TEXT(s.security.key_source.find("keys/formation.key") != std::string::npos, f);
  }
}
