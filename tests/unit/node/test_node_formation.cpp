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
  // The formation lead's "lead" is the reference: its law runs with a zero lead deviation.
  CHECK(f->node(0).source() == fnode::LeadSource::reference);
  CHECK(f->node(0).last().lead_dev == fnode::Deviation{});
}

TEST(NodeFormation, FollowersTrackThroughLossDelayAndDuplication) {
  const std::uint64_t seed = nodetest::seed();
  auto f = std::make_unique<Chain>(s, vehicle::NodeTiming{}, seed);
  hal::fake::FaultConfig faults;
  faults.drop_ppm = 200'000;       // 20 % of deliveries lost
  faults.delay_ppm = 100'000;      // 10 % delayed ...
  faults.delay_steps = 2;          // ... by two more periods (age 3 > max_state_age 2: stale)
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
  CHECK(seq2 > 0);  // duplicates are refused
  CHECK(f->node(1).rejects().total(proto::Reject::stale) > 0);  // so are the delayed frames
  CHECK_TRUE(f->metrics().convergence_time().has_value());
  CHECK(e2 <= band);
  CHECK(e3 <= band);
}

namespace {

/// Largest per-period change of the commands of vehicle i over `ticks` periods (steps f).
struct Jump {
  double vdot{0}, omega{0};
};
Jump run_and_measure_jump(Chain& f, std::size_t i, int ticks) {
  Jump j;
  double pv = fx::host::to_double(f.actuator(i).last.v_dot);
  double pw = fx::host::to_double(f.actuator(i).last.omega);
  for (int k = 0; k < ticks; ++k) {
    f.step();
    const double v = fx::host::to_double(f.actuator(i).last.v_dot);
    const double w = fx::host::to_double(f.actuator(i).last.omega);
    j.vdot = std::max(j.vdot, std::abs(v - pv));
    j.omega = std::max(j.omega, std::abs(w - pw));
    pv = v;
    pw = w;
  }
  return j;
}

}  // namespace

TEST(NodeFormation, LeadLossDegradesWithinTimeoutAndRecovers) {
  auto f = std::make_unique<Chain>(s);
  const auto& cfg = f->config(1);
  f->run_until(2.5);
  CHECK(f->node(1).mode() == proto::Mode::normal);
  f->bus().detach(0);  // V1 goes silent (keeps driving)
  const std::uint32_t t_loss = f->tick();
  std::uint32_t t_lost = 0;
  while (f->node(1).mode() == proto::Mode::normal && f->tick() < t_loss + 100) f->step();
  t_lost = f->tick() - 1;  // the tick of the step that changed the mode
  // V2 received V1's last frame (sent at t_loss - 1) at t_loss; it is stale when older
  // than lead_timeout_ticks: at t_loss + lead_timeout_ticks + 1 exactly.
  CHECK(f->node(1).mode() == proto::Mode::lead_lost);
  UNSIGNED_LONGS_EQUAL(t_loss + cfg.lead_timeout_ticks + 1, t_lost);
  // Held for hold_ticks, then reference tracking (the lead's ideal slot).
  f->run_until(f->time() + (cfg.hold_ticks + 1) * s.sim.period());
  CHECK(f->node(1).mode() == proto::Mode::reference_only);
  CHECK(f->node(1).source() == fnode::LeadSource::slot);
  f->run_until(f->time() + 0.2);  // one more status period at least
  const auto st = f->status_of(2);
  CHECK_TRUE(st.has_value());
  CHECK(st->mode == proto::Mode::reference_only);
  CHECK((st->faults & proto::fault::lead_stale) != 0);
  bool saw_lead_lost = false;
  for (const auto& m : f->status_log(2)) saw_lead_lost = saw_lead_lost || m.mode == proto::Mode::lead_lost;
  CHECK_TRUE(saw_lead_lost);
  // V2 keeps tracking the reference (its own slot) during the loss.
  double worst = 0;
  while (f->time() < 3.5 - 1e-9) {
    f->step();
    worst = std::max(worst, f->slot_error(1));
  }
  std::printf("\n  lead lost at 2.5 TU: degraded after %u ticks, V2 slot error during loss <= %.2e DU\n",
              t_lost - t_loss, worst);
  CHECK(worst <= band);
  // Reference tracking is the law with the lead at its ideal slot: a zero lead deviation
  // once the blend from the held state is over (the controller takes the lead's
  // deviation as the node chose it and has no substitution of its own).
  CHECK(f->node(1).last().law_ran);
  CHECK(f->node(1).last().lead_dev == fnode::Deviation{});
  // Recovery: frames return, the node is back to normal at once.
  f->bus().attach(0);
  f->step();
  f->step();
  CHECK(f->node(1).mode() == proto::Mode::normal);
  CHECK(f->node(1).source() == fnode::LeadSource::lead);
  f->run_until(4.0);
  CHECK((f->status_of(2)->faults & proto::fault::lead_stale) == 0);
  CHECK(f->status_of(2)->mode == proto::Mode::normal);
}

namespace {

/// V1 goes silent and its drive fails (coasts) for 1 TU, so it falls ~0.5 DU behind its
/// slot; then it comes back. Returns the largest per-period command change of V2 in the
/// 60 periods after recovery, and the lead-deviation step dU the law sees.
struct Recovery {
  Jump before, after;
  double du{0};  // |kp ddx + kv ddv| of the lead-state step V2 ramps over
};
Recovery lead_comes_back(const scenario::Scenario& s, std::uint32_t blend_ticks) {
  vehicle::NodeTiming timing;
  timing.blend_ticks = blend_ticks;
  auto f = std::make_unique<Chain>(s, timing);
  Recovery r;
  f->run_until(2.0);
  r.before = run_and_measure_jump(*f, 1, 50);
  f->bus().detach(0);
  f->set_coast(0, true);
  f->run_until(3.5);
  f->set_coast(0, false);
  const fnode::Deviation used = f->node(1).last().lead_dev;
  f->bus().attach(0);
  f->step();  // the first frame after the loss is delivered at the end of this period
  r.after = run_and_measure_jump(*f, 1, 60);
  const fnode::Deviation got = f->node(1).lead_deviation();
  const auto& g = s.vehicles[1].gains;
  const double dx = fx::host::to_double(got.dx - used.dx), dy = fx::host::to_double(got.dy - used.dy);
  const double dvx = fx::host::to_double(got.dvx - used.dvx), dvy = fx::host::to_double(got.dvy - used.dvy);
  r.du = std::hypot(g.kp * dx + g.kv * dvx, g.kp * dy + g.kv * dvy);
  return r;
}

}  // namespace

TEST(NodeFormation, RecoveryHasNoCommandJump) {
  const std::uint32_t n = vehicle::NodeTiming{}.blend_ticks;
  const Recovery blended = lead_comes_back(s, n);
  const Recovery hard = lead_comes_back(s, 1);
  // Bound (docs/node.md): the ramp spreads the lead-state step dU over N periods, on top
  // of the command's own variation. |d v_dot| <= |(du, dw)| and |d omega| <= |(du, dw)| / v
  // (v >= v_min; here v > 1 DU/TU); the own variation is bounded by the same quantity for
  // the vehicle's own correction, so the bound is 2 dU / N + the fault-free variation.
  const double bound_vdot = 2 * blended.du / n + blended.before.vdot;
  std::printf("\n  recovery: lead step dU = %.3f DU/TU^2; max |d v_dot| per period: blended (N=%u) %.4f, "
              "unblended %.4f, fault-free %.4f; bound %.4f; max |d omega|: blended %.4f, unblended %.4f\n",
              blended.du, n, blended.after.vdot, hard.after.vdot, blended.before.vdot, bound_vdot,
              blended.after.omega, hard.after.omega);
  CHECK(blended.du > 0.3);  // the scenario does produce a large lead step
  CHECK(blended.after.vdot <= bound_vdot);
  CHECK(hard.after.vdot > bound_vdot);  // the same recovery without the ramp violates the bound
}

TEST(NodeFormation, LostLeadIsReplacedByItsOwnLead) {
  struct Result {
    double spacing_to_v1{0};   // V3 to V1 at 3.5 TU
    double dev_error{0};       // |lead state V3 used - V1's true deviation from its slot|
    fnode::LeadSource src{};
    std::optional<proto::Status> st;
  };
  auto run = [&](bool substitute) {
    vehicle::NodeTiming timing;
    timing.substitute_lead_lead = substitute;
    auto f = std::make_unique<Chain>(s, timing);
    f->run_until(2.5);
    f->bus().detach(1);     // V2 silent (and deaf)
    f->set_coast(0, true);  // V1's drive fails: V1 leaves its slot, V3 should follow V1
    f->run_until(3.5);
    Result r;
    const sim::UnicycleState v1 = f->plant(0);
    const auto ref = s.reference.position(f->time());
    f->step();
    const fnode::Deviation used = f->node(2).last().lead_dev;
    r.dev_error = std::hypot(fx::host::to_double(used.dx) - (v1.x - ref.x - s.vehicles[0].slot.x),
                             fx::host::to_double(used.dy) - (v1.y - ref.y - s.vehicles[0].slot.y));
    r.spacing_to_v1 = f->spacing_error(2, 0);
    r.src = f->node(2).source();
    r.st = f->status_of(3);
    return r;
  };
  const Result with = run(true);
  const Result without = run(false);
  // The substitute lead is V1's deviation applied to V2's slot; V3 received V1's frame of
  // the previous period and extrapolated it one period with V1's deviation rate, so
  // the error is the frame's rounding (2^-15 DU) plus the deviation acceleration's
  // |a| T^2 / 2 over T = 1 period (|a| <= a_r + a_max = 2.2 DU/TU^2): 1.1e-4 DU.
  const double dt = s.sim.period();
  const double tol = std::ldexp(1.0, -15) + 0.5 * 2.2 * dt * dt;
  std::printf("\n  V2 lost, V1 drifting: V3 uses V1's deviation to %.1e DU (tol %.1e); V3 spacing error to V1 "
              "at 3.5 TU: with substitute %.3f, reference-only %.3f DU\n",
              with.dev_error, tol, with.spacing_to_v1, without.spacing_to_v1);
  CHECK(with.src == fnode::LeadSource::lead_lead);
  CHECK(without.src == fnode::LeadSource::slot);
  CHECK_TRUE(with.st.has_value());
  CHECK(with.st->mode == proto::Mode::normal);
  CHECK((with.st->faults & proto::fault::lead_stale) != 0);
  CHECK(with.dev_error <= tol);
  CHECK(with.spacing_to_v1 < without.spacing_to_v1);  // V3 follows the drifting V1
}
