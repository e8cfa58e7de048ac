// Closed-loop tests of three vehicle nodes on the fake bus (V1 -> V2 -> V3, case 4).
// The bounds are the scenario's own requirement (Sec. VI.A: every trailing vehicle
// within 10 % of its desired separation) and, for the command jump on recovery, the
// law's sensitivity to the lead state divided by the blend length (docs/node.md).
#include <CppUTest/TestHarness.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>

#include "node_harness.hpp"

namespace {

using nodetest::Formation;
using Chain = Formation<3>;

double max_spacing_error(Chain& f, double from, double to, double& worst_v2, double& worst_v3) {
  worst_v2 = 0;
  worst_v3 = 0;
  f.run_until(from);
  while (f.time() < to - 1e-9) {
    f.step();
    worst_v2 = std::max(worst_v2, f.spacing_error(1, 0));
    worst_v3 = std::max(worst_v3, f.spacing_error(2, 1));
  }
  return std::max(worst_v2, worst_v3);
}

}  // namespace

TEST_GROUP(NodeFormation) {
  scenario::Scenario s = nodetest::chain_scenario();
  // 10 % of the desired distance |d| = 0.1 sqrt(2) DU of both followers.
  double band = 0.10 * std::hypot(0.1, 0.1);
};

TEST(NodeFormation, FaultFreeChainConvergesAndStaysNormal) {
  auto f = std::make_unique<Chain>(s);
  double e2 = 0, e3 = 0;
  max_spacing_error(*f, 3.0, 6.0, e2, e3);
  std::printf("\n  fault-free: max spacing error t in [3, 6] TU: V2 %.2e, V3 %.2e DU (band %.2e)\n", e2, e3, band);
  CHECK_TRUE(f->metrics().convergence_time().has_value());
  CHECK(e2 <= band);
  CHECK(e3 <= band);
  for (std::size_t i = 0; i < 3; ++i) {
    CHECK(f->node(i).mode() == proto::Mode::normal);
    for (std::uint8_t r = 0; r < proto::reject_count; ++r) {
      UNSIGNED_LONGS_EQUAL(0, f->node(i).rejects().total(static_cast<proto::Reject>(r)));
    }
  }
  CHECK(f->node(1).source() == fnode::LeadSource::lead);
  CHECK(f->node(2).source() == fnode::LeadSource::lead);
}

TEST(NodeFormation, FollowersTrackThroughLossDelayAndDuplication) {
  const std::uint64_t seed = nodetest::seed();
  auto f = std::make_unique<Chain>(s, vehicle::NodeTiming{}, seed);
  hal::fake::FaultConfig faults;
  faults.drop_ppm = 200'000;       // 20 % of deliveries lost
  faults.delay_ppm = 100'000;      // 10 % delayed ...
  faults.delay_steps = 2;          // ... by two more periods (age 3 <= max_frame_age 4)
  faults.duplicate_ppm = 100'000;  // 10 % delivered twice
  f->bus().set_faults(faults);
  double e2 = 0, e3 = 0;
  max_spacing_error(*f, 3.0, 6.0, e2, e3);
  const auto& st = f->bus().fault_stats();
  const auto seq2 = f->node(1).rejects().total(proto::Reject::sequence);
  std::printf("\n  20%% loss, 10%% delay(2), 10%% dup: max spacing error t in [3, 6]: V2 %.2e, V3 %.2e DU"
              " (band %.2e); faults dropped %u delayed %u duplicated %u; V2 sequence rejects %u\n",
              e2, e3, band, st.dropped, st.delayed, st.duplicated, seq2);
  CHECK(st.dropped > 0 && st.delayed > 0 && st.duplicated > 0);
  CHECK(seq2 > 0);  // duplicates (and delayed frames overtaken by newer ones) are refused
  CHECK_TRUE(f->metrics().convergence_time().has_value());
  CHECK(e2 <= band);
  CHECK(e3 <= band);
}
