// SeqTracker: the window rule incl. wraparound, both resync rules, counts, and a
// randomized channel (loss, duplication, reordering) checked against a shadow model
// that knows the unwrapped send index of every frame.
#include <CppUTest/TestHarness.h>

#include <cstdint>
#include <deque>
#include <random>

#include "protocol/seq_tracker.hpp"
#include "seed.hpp"

using proto::SeqClass;

TEST_GROUP(SeqTracker){};

TEST(SeqTracker, ConsecutiveCountersAreFreshAcrossTheWrap) {
  proto::FrameSeqTracker t;
  CHECK(t.observe(14, 0).cls == SeqClass::first);
  for (std::uint32_t i = 1; i < 100; ++i) {
    const auto v = t.observe((14 + i) % 16, i);
    CHECK(v.cls == SeqClass::fresh);
    CHECK(v.accepted());
  }
  CHECK_EQUAL(100u, t.counts().accepted);
  CHECK_EQUAL(0u, t.counts().lost);
}

TEST(SeqTracker, GapsCountTheLostFramesIncludingAcrossTheWrap) {
  proto::FrameSeqTracker t;
  (void)t.observe(0, 0);
  auto v = t.observe(3, 1);
  CHECK(v.cls == SeqClass::gap);
  CHECK_EQUAL(2u, v.lost);
  v = t.observe(14, 2);  // 3 -> 14: d = 11 >= 8 -> backwards, not a gap of 10
  CHECK(v.cls == SeqClass::backwards);
  v = t.observe(10, 3);  // d = 7: the largest forward step, 6 lost
  CHECK(v.cls == SeqClass::gap);
  CHECK_EQUAL(6u, v.lost);
  v = t.observe(1, 4);   // 10 -> 1 through the wrap: d = 7
  CHECK(v.cls == SeqClass::gap);
  CHECK_EQUAL(6u, v.lost);
  CHECK_EQUAL(3u, t.counts().gaps);
  CHECK_EQUAL(14u, t.counts().lost);
  CHECK_EQUAL(1u, t.counts().backwards);
}

TEST(SeqTracker, RepeatedAndBackwardsAreRejectedAndDoNotMoveTheWindow) {
  proto::FrameSeqTracker t;
  (void)t.observe(5, 0);
  CHECK(t.observe(5, 0).cls == SeqClass::repeated);
  CHECK(t.observe(4, 1).cls == SeqClass::backwards);
  CHECK(t.observe(13, 1).cls == SeqClass::backwards);  // d = 8: half range counts as backwards
  CHECK_EQUAL(5u, t.last());
  CHECK(t.observe(6, 2).cls == SeqClass::fresh);
  CHECK_EQUAL(1u, t.counts().repeated);
  CHECK_EQUAL(2u, t.counts().backwards);
  const proto::SeqVerdict rep{SeqClass::repeated, 0};
  CHECK_FALSE(rep.accepted());
}

TEST(SeqTracker, ResyncAfterSilenceLongerThanTheWindow) {
  proto::FrameSeqTracker t;  // default: 8 ticks for a counter sent every tick
  (void)t.observe(3, 100);
  CHECK(t.observe(3, 107).cls == SeqClass::repeated);  // 7 ticks: still decidable
  const auto v = t.observe(3, 108);                    // 8 ticks: the counter may have wrapped
  CHECK(v.cls == SeqClass::resync);
  CHECK_EQUAL(1u, t.counts().resyncs);
  CHECK(t.observe(4, 109).cls == SeqClass::fresh);
  // The receiver tick itself wraps modulo 2^32.
  proto::FrameSeqTracker u(80);  // a frame every 10 ticks: 8 periods
  (void)u.observe(1, 0xFFFFFFF0u);
  CHECK(u.observe(2, 0x00000000u + 5u).cls == SeqClass::fresh);  // 21 ticks later
  CHECK(u.observe(2, 5u + 80u).cls == SeqClass::resync);
}

TEST(SeqTracker, ResyncAfterARunOfConsecutiveBackwardsCounters) {
  // A sender that restarted: last accepted 10, then 3, 4, 5: rejected twice, then
  // accepted as a resync on the third consecutive counter.
  proto::FrameSeqTracker t;
  (void)t.observe(10, 0);
  CHECK(t.observe(3, 1).cls == SeqClass::backwards);
  CHECK(t.observe(4, 2).cls == SeqClass::backwards);
  CHECK(t.observe(5, 3).cls == SeqClass::resync);
  CHECK(t.observe(6, 4).cls == SeqClass::fresh);
  // Non-consecutive backwards counters never resync.
  proto::FrameSeqTracker u;
  (void)u.observe(10, 0);
  for (std::uint32_t i = 0; i < 20; ++i) CHECK(u.observe(i % 2 == 0 ? 3 : 5).cls == SeqClass::backwards);
  // resync_run = 0 disables the rule.
  proto::FrameSeqTracker w(8, 0);
  (void)w.observe(10, 0);
  for (std::uint32_t s = 3; s < 6; ++s) CHECK(w.observe(s, s).cls == SeqClass::backwards);
}

TEST(SeqTracker, SyncTickTrackerWrapsAtTwoToThe32) {
  proto::SyncTracker t;
  (void)t.observe(0xFFFFFFFEu);
  CHECK(t.observe(0xFFFFFFFFu).cls == SeqClass::fresh);
  CHECK(t.observe(0u).cls == SeqClass::fresh);
  auto v = t.observe(1000u);
  CHECK(v.cls == SeqClass::gap);
  CHECK_EQUAL(999u, v.lost);
  CHECK(t.observe(999u).cls == SeqClass::backwards);
  CHECK(t.observe(1000u).cls == SeqClass::repeated);
  // World restarted at tick 0: three consecutive ticks resync.
  CHECK(t.observe(0u).cls == SeqClass::backwards);
  CHECK(t.observe(1u).cls == SeqClass::backwards);
  CHECK(t.observe(2u).cls == SeqClass::resync);
}

TEST(SeqTracker, AgeAndStaleness) {
  proto::FrameSeqTracker t;
  CHECK(t.stale(0, 100));
  (void)t.observe(0, 50);
  CHECK_EQUAL(3u, t.age(53));
  CHECK_FALSE(t.stale(53, 3));
  CHECK(t.stale(54, 3));
  (void)t.observe(0, 54);  // repeated: does not refresh
  CHECK(t.stale(54, 3));
  t.reset();
  CHECK_FALSE(t.has_value());
  CHECK(t.observe(9, 60).cls == SeqClass::first);
}

TEST(SeqTracker, RandomChannelAgainstShadowModel) {
  // The sender emits index n = 0, 1, 2, ... (counter n mod 16), one per tick. The
  // channel drops bursts of 1..4 frames (never two bursts back to back), duplicates,
  // and swaps neighbours (never twice in a row, and not within 3 frames after a burst).
  // The model knows n and the last accepted index L: n == L repeated, n < L backwards,
  // n > L gap of n - L - 1. By construction every forward step is at most 6 and every
  // backward step 1, inside the 4-bit window.
  auto g = prototest::rng(21);
  for (int trial = 0; trial < 200; ++trial) {
    std::deque<std::uint64_t> wire;
    std::uint64_t n = 0;
    int quiet = 0;  // frames left in which neither a burst nor a swap may start
    bool swapped = false;
    for (int i = 0; i < 500; ++i, ++n) {
      const auto r = g() % 100;
      if (r < 10 && quiet == 0) {
        n += g() % 4;  // a burst of 1..4 lost frames (the loop adds the last one)
        quiet = 3;
        continue;
      }
      wire.push_back(n);
      if (r >= 10 && r < 15) wire.push_back(n);  // duplicate
      const bool swap = r >= 15 && r < 25 && quiet == 0 && !swapped && wire.size() >= 2;
      if (swap) std::swap(wire[wire.size() - 1], wire[wire.size() - 2]);
      swapped = swap;
      if (quiet > 0) --quiet;
    }
    proto::FrameSeqTracker t(0xFFFFFFFFu, 0);  // window rule only
    bool have = false;
    std::uint64_t last = 0;
    std::uint64_t lost = 0;
    for (std::uint64_t m : wire) {
      const auto v = t.observe(static_cast<std::uint32_t>(m % 16));
      if (!have) {
        CHECK(v.cls == SeqClass::first);
      } else if (m == last) {
        CHECK(v.cls == SeqClass::repeated);
      } else if (m < last) {
        CHECK(v.cls == SeqClass::backwards);
      } else {
        CHECK(v.cls == (m == last + 1 ? SeqClass::fresh : SeqClass::gap));
        CHECK_EQUAL(m - last - 1, v.lost);
        lost += m - last - 1;
      }
      if (v.accepted()) {
        have = true;
        last = m;
      }
    }
    CHECK_EQUAL(lost, t.counts().lost);
  }
}

TEST(SeqTracker, SampleAgeFromTheTickCounter) {
  CHECK_EQUAL(1u, proto::sample_age(100, 99 % 16));
  CHECK_EQUAL(0u, proto::sample_age(16, 0));
  CHECK_EQUAL(2u, proto::sample_age(0x10000001u, 0xF));  // across the 4-bit wrap
  CHECK_EQUAL(15u, proto::sample_age(5, 6));               // from the future: looks maximally old
  CHECK(proto::sample_age(5, 6) > proto::max_state_age);
}
