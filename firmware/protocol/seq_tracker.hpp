// Receiver-side classification of sequence counters (docs/protocol.md, "Counters").
//
// One SeqTracker per received stream (sender x kind). It keeps the last accepted
// counter and the receiver tick at which it arrived, and classifies each new counter:
//
//   d = (seq - last) mod 2^Bits
//   d == 0                 repeated   (CAN can deliver a frame twice: an error in the
//                                      last EOF bit makes the sender retransmit a frame
//                                      some receivers already accepted)
//   1 <= d < 2^(Bits-1)    fresh (d == 1) or gap with d - 1 frames lost
//   d >= 2^(Bits-1)        backwards  (older than the last accepted frame)
//
// Two rules accept a counter that the window alone would reject, so that a sender that
// restarted or a long silence never locks a stream out:
//   - resync by time: if at least `resync_after_ticks` receiver ticks passed since the
//     last accepted frame, the counter may have wrapped any number of times; it is
//     accepted as `resync`. Set it to half the counter range times the sender's period
//     in ticks (8 ticks for a 4-bit counter sent every tick; the default).
//   - resync by run: `resync_run` consecutive backwards counters, each one more than the
//     previous (a sender that restarted its counter), are accepted as `resync`.
//
// Fixed size (a few words), no heap, constexpr, noexcept; observe() costs a handful of
// integer operations.
#pragma once

#include <cstdint>

namespace proto {

enum class SeqClass : std::uint8_t {
  first,      ///< first counter seen (accepted)
  fresh,      ///< the next counter (accepted)
  gap,        ///< accepted; `lost` frames are missing in between
  repeated,   ///< same counter as the last accepted (rejected)
  backwards,  ///< older than the last accepted (rejected)
  resync,     ///< accepted although the window could not decide (see the rules above)
};

struct SeqVerdict {
  SeqClass cls{SeqClass::first};
  std::uint32_t lost{0};  ///< frames missing before this one (gap only)
  [[nodiscard]] constexpr bool accepted() const noexcept {
    return cls != SeqClass::repeated && cls != SeqClass::backwards;
  }
};

struct SeqCounts {
  std::uint32_t accepted{0};  ///< first + fresh + gap + resync
  std::uint32_t gaps{0};      ///< gap events
  std::uint32_t lost{0};      ///< frames lost in gap events
  std::uint32_t repeated{0};
  std::uint32_t backwards{0};
  std::uint32_t resyncs{0};
};

template <unsigned Bits>
class SeqTracker {
  static_assert(Bits >= 2 && Bits <= 32, "SeqTracker: counter width must be 2..32 bits");

 public:
  static constexpr std::uint32_t mask = Bits == 32 ? 0xFFFFFFFFu : (std::uint32_t{1} << (Bits % 32)) - 1u;
  static constexpr std::uint32_t half = std::uint32_t{1} << (Bits - 1);

  constexpr explicit SeqTracker(std::uint32_t resync_after_ticks = half, std::uint8_t resync_run = 3) noexcept
      : resync_after_(resync_after_ticks), resync_run_(resync_run) {}

  /// Classify counter `seq` (taken modulo 2^Bits) arriving at receiver tick `now`
  /// (any free-running tick; only differences are used, modulo 2^32).
  [[gnu::always_inline]] constexpr SeqVerdict observe(std::uint32_t seq, std::uint32_t now) noexcept {
    return classify(seq & mask, now, true);
  }

  /// As observe(seq, now) without the resync-by-time rule (no receiver clock).
  constexpr SeqVerdict observe(std::uint32_t seq) noexcept { return classify(seq & mask, 0, false); }

  [[nodiscard]] constexpr bool has_value() const noexcept { return has_; }
  [[nodiscard]] constexpr std::uint32_t last() const noexcept { return last_; }
  /// Receiver ticks since the last accepted counter (meaningless before the first).
  [[nodiscard]] constexpr std::uint32_t age(std::uint32_t now) const noexcept { return now - last_tick_; }
  /// True before the first accepted counter or when it is older than `limit` ticks.
  [[nodiscard]] constexpr bool stale(std::uint32_t now, std::uint32_t limit) const noexcept {
    return !has_ || age(now) > limit;
  }
  [[nodiscard]] constexpr const SeqCounts& counts() const noexcept { return counts_; }
  /// Forget the stream (counts are kept).
  constexpr void reset() noexcept {
    has_ = false;
    run_ = 0;
  }

 private:
  [[gnu::always_inline]] static constexpr void inc(std::uint32_t& c, std::uint32_t by = 1) noexcept {
    c = (c > UINT32_MAX - by) ? UINT32_MAX : c + by;
  }

  [[gnu::always_inline]] constexpr SeqVerdict accept(std::uint32_t seq, std::uint32_t now, SeqVerdict v) noexcept {
    has_ = true;
    last_ = seq;
    last_tick_ = now;
    run_ = 0;
    inc(counts_.accepted);
    if (v.cls == SeqClass::gap) {
      inc(counts_.gaps);
      inc(counts_.lost, v.lost);
    }
    if (v.cls == SeqClass::resync) inc(counts_.resyncs);
    return v;
  }

  // Forced inline: a receiver calls it once per accepted state frame, and the call
  // (the 8-byte verdict returned through memory) costs a third of it on ARMv6-M.
  [[gnu::always_inline]] constexpr SeqVerdict classify(std::uint32_t seq, std::uint32_t now, bool timed) noexcept {
    if (!has_) return accept(seq, now, {SeqClass::first, 0});
    if (timed && now - last_tick_ >= resync_after_) return accept(seq, now, {SeqClass::resync, 0});
    const std::uint32_t d = (seq - last_) & mask;
    if (d == 0) {
      inc(counts_.repeated);
      run_ = 0;
      return {SeqClass::repeated, 0};
    }
    if (d < half) return accept(seq, now, d == 1 ? SeqVerdict{SeqClass::fresh, 0} : SeqVerdict{SeqClass::gap, d - 1});
    // Backwards: part of a run of consecutive counters (a restarted sender)?
    run_ = (run_ > 0 && seq == ((run_seq_ + 1u) & mask)) ? static_cast<std::uint8_t>(run_ + 1u) : std::uint8_t{1};
    run_seq_ = seq;
    if (resync_run_ > 0 && run_ >= resync_run_) return accept(seq, now, {SeqClass::resync, 0});
    inc(counts_.backwards);
    return {SeqClass::backwards, 0};
  }

  std::uint32_t resync_after_;
  std::uint8_t resync_run_;
  bool has_{false};
  std::uint8_t run_{0};
  std::uint32_t last_{0};
  std::uint32_t last_tick_{0};
  std::uint32_t run_seq_{0};
  SeqCounts counts_{};
};

/// Age in ticks of a sample whose frame counter is the low 4 bits of the tick it was
/// sampled at (the rule for STATE_*, SENSOR_* and ACTUATOR frames in lockstep), seen at
/// receiver tick `now`: (now - seq) mod 16. Meaningful for ages below 16 ticks; a
/// receiver rejects the sample as stale when the age exceeds its limit
/// (docs/protocol.md, "Staleness").
[[nodiscard]] constexpr std::uint32_t sample_age(std::uint32_t now, std::uint32_t seq) noexcept {
  return (now - seq) & 0xFu;
}

/// Default staleness limits in control ticks (docs/protocol.md, "Staleness"): a lead
/// state older than max_state_age is not used; after lead_lost_ticks without a usable
/// one the follower enters Mode::lead_lost; after sync_lost_ticks without SYNC a vehicle
/// sets fault::sync_lost.
inline constexpr std::uint32_t max_state_age = 2;
inline constexpr std::uint32_t lead_lost_ticks = 5;
inline constexpr std::uint32_t sync_lost_ticks = 3;

/// The tracker for the 4-bit counters of the periodic frames.
using FrameSeqTracker = SeqTracker<4>;
static_assert(sizeof(FrameSeqTracker) <= 48, "a tracker per stream must stay small");
/// The tracker for the 32-bit SYNC tick.
using SyncTracker = SeqTracker<32>;

}  // namespace proto
