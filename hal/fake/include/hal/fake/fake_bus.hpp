// An in-memory CAN bus for tests and batch runs: `Ports` ports on one bus, seeded fault
// injection, no heap, no OS.
//
// Model:
//  - Port::send() validates the frame and puts it "on the wire" (a table of `InFlight`
//    entries shared by the bus); it is delivered by the next FakeBus::step(). Within a
//    step, frames are delivered in CAN arbitration order (lowest identifier first,
//    11-bit before 29-bit with the same base identifier, send order among equals),
//    unless the reorder fault shuffles that step.
//  - Delivery goes to every other attached port that is not bus-off and whose filters
//    pass the frame; the sender never receives its own frame (like SocketCAN with
//    CAN_RAW_RECV_OWN_MSGS off). Each port has an RX queue of `RxDepth` frames; a frame
//    arriving at a full queue is lost and the port's next receive() after the frames
//    queued before the loss returns CanStatus::overrun once (rx_lost counts each frame).
//  - Faults are drawn per delivery (one frame to one receiver) from a splitmix64 PRNG
//    seeded in the constructor or by reseed(), so a failing test is reproduced by its
//    seed. Probabilities are in parts per million (integers: no floating point here).
//      drop       the receiver does not get the frame
//      delay      the receiver gets it `delay_steps` steps later (no further faults)
//      duplicate  the receiver gets it twice
//      corrupt    one bit of the payload (or of the id when len == 0) is flipped, or, one
//                 time in four, the length is changed; the result is still a valid
//                 frame and is then filtered like any other
//      reorder    per step with >= 2 frames due: the step's frames are shuffled instead
//                 of arbitration order
//    Forced states: force_state() makes a port error-passive (reported only) or bus-off
//    (send() returns bus_off, nothing is delivered to it) until forced back to
//    error_active. set_tx_blocked() makes send() return tx_full. detach() unplugs.
//  - Cost: send O(1); step O(D * Ports + D^2) for D frames due (insertion sort);
//    receive O(1). Memory: Ports * RxDepth frames + InFlight entries, all inside the
//    object (declare it static or as a member; it is big for large parameters).
//  - Not thread-safe: one thread drives the bus and all its ports.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "hal/can_port.hpp"

namespace hal::fake {

/// Fault probabilities, parts per million per delivery (reorder: per step).
struct FaultConfig {
  std::uint32_t drop_ppm{0};
  std::uint32_t delay_ppm{0};
  std::uint32_t delay_steps{1};  ///< extra steps a delayed frame waits (>= 1)
  std::uint32_t duplicate_ppm{0};
  std::uint32_t corrupt_ppm{0};
  std::uint32_t reorder_ppm{0};
};

/// How many faults were applied since construction / reseed().
struct FaultStats {
  std::uint32_t dropped{0};
  std::uint32_t delayed{0};
  std::uint32_t duplicated{0};
  std::uint32_t corrupted{0};
  std::uint32_t reordered_steps{0};
};

inline constexpr std::uint32_t ppm_one = 1'000'000u;  ///< probability 1

/// splitmix64: tiny, seedable, good enough for fault draws (not for cryptography).
class Prng {
 public:
  explicit constexpr Prng(std::uint64_t seed = 1) noexcept : state_(seed) {}
  constexpr void reseed(std::uint64_t seed) noexcept { state_ = seed; }
  constexpr std::uint64_t next64() noexcept {
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  constexpr std::uint32_t next32() noexcept { return static_cast<std::uint32_t>(next64() >> 32); }
  /// Uniform in [0, n) (n > 0), by multiply-shift (no division).
  constexpr std::uint32_t below(std::uint32_t n) noexcept {
    return static_cast<std::uint32_t>((static_cast<std::uint64_t>(next32()) * n) >> 32);
  }
  /// True with probability ppm / 1e6. ppm == 0 never draws (keeps sequences stable when
  /// a fault is disabled); ppm >= 1e6 is always true without drawing.
  constexpr bool chance(std::uint32_t ppm) noexcept {
    if (ppm == 0) return false;
    if (ppm >= ppm_one) return true;
    return below(ppm_one) < ppm;
  }

 private:
  std::uint64_t state_;
};

/// CAN arbitration key: smaller wins. Bits, most significant first: base id (11), RTR
/// or SRR, IDE, extended id low 18 bits, RTR of an extended frame.
[[nodiscard]] constexpr std::uint32_t arbitration_key(const CanFrame& f) noexcept {
  if (!f.extended) {
    return ((f.id & CanFrame::std_id_mask) << 21) | (f.remote ? (1u << 20) : 0u);
  }
  const std::uint32_t base = (f.id >> 18) & CanFrame::std_id_mask;
  return (base << 21) | (1u << 20) | (1u << 19) | ((f.id & 0x3FFFFu) << 1) | (f.remote ? 1u : 0u);
}

template <std::size_t Ports, std::size_t RxDepth = 64, std::size_t InFlight = 256, std::size_t MaxFilters = 16>
class FakeBus {
  static_assert(Ports >= 1 && Ports <= 64, "FakeBus: 1..64 ports");
  static_assert(RxDepth >= 1 && RxDepth <= 65535, "FakeBus: RxDepth in 1..65535");
  static_assert(InFlight >= 1 && InFlight <= 65535, "FakeBus: InFlight in 1..65535");
  static_assert(MaxFilters >= 1 && MaxFilters <= 1024, "FakeBus: MaxFilters in 1..1024");

  static constexpr std::uint8_t from_outside = 0xFF;  // inject(): no sending port
  static constexpr std::uint8_t to_all = 0xFF;

 public:
  class Port final : public CanPort {
   public:
    Port() noexcept = default;

    /// ok, tx_full (bus table full or set_tx_blocked), bus_off (forced), invalid_frame,
    /// not_ready (detached).
    [[nodiscard]] CanStatus send(const CanFrame& frame) noexcept override {
      if (!is_valid(frame)) return CanStatus::invalid_frame;
      if (!attached_) { ++counters_.tx_errors; return CanStatus::not_ready; }
      if (state_ == CanState::bus_off) { ++counters_.tx_errors; return CanStatus::bus_off; }
      if (tx_blocked_ || !bus_->enqueue(frame, index_, to_all, bus_->now_)) {
        ++counters_.tx_would_block;
        return CanStatus::tx_full;
      }
      ++counters_.tx_frames;
      return CanStatus::ok;
    }

    /// ok, empty, overrun (once per loss event, at the position of the loss).
    [[nodiscard]] CanStatus receive(CanFrame& out) noexcept override {
      if (lost_pending_ && before_loss_ == 0) {
        lost_pending_ = false;
        ++counters_.overruns;
        return CanStatus::overrun;
      }
      if (count_ == 0) return CanStatus::empty;
      out = rx_[head_];
      head_ = (head_ + 1) % RxDepth;
      --count_;
      if (lost_pending_) --before_loss_;
      ++counters_.rx_frames;
      return CanStatus::ok;
    }

    /// ok, too_many_filters, invalid_argument (id/mask out of range).
    [[nodiscard]] CanStatus set_filters(std::span<const CanFilter> filters) noexcept override {
      if (filters.size() > MaxFilters) return CanStatus::too_many_filters;
      for (const CanFilter& f : filters) {
        const std::uint32_t lim = f.extended ? CanFrame::ext_id_mask : CanFrame::std_id_mask;
        if ((f.id & ~lim) != 0u || (f.mask & ~lim) != 0u) return CanStatus::invalid_argument;
      }
      for (std::size_t i = 0; i < filters.size(); ++i) filters_[i] = filters[i];
      n_filters_ = filters.size();
      return CanStatus::ok;
    }

    [[nodiscard]] std::size_t filter_capacity() const noexcept override { return MaxFilters; }
    [[nodiscard]] CanState state() const noexcept override { return state_; }
    [[nodiscard]] CanCounters counters() const noexcept override { return counters_; }

    /// Frames waiting in the RX queue.
    [[nodiscard]] std::size_t rx_pending() const noexcept { return count_; }
    [[nodiscard]] std::size_t index() const noexcept { return index_; }

   private:
    friend class FakeBus;

    void deliver(const CanFrame& f) noexcept {
      if (!matches_any(std::span<const CanFilter>(filters_.data(), n_filters_), f)) return;
      if (count_ == RxDepth) {
        if (!lost_pending_) { lost_pending_ = true; before_loss_ = count_; }
        ++counters_.rx_lost;
        return;
      }
      rx_[(head_ + count_) % RxDepth] = f;
      ++count_;
    }

    void set_state(CanState s) noexcept {
      if (s == CanState::bus_off && state_ != CanState::bus_off) ++counters_.bus_off_events;
      state_ = s;
      counters_.tec = s == CanState::bus_off ? 256 : (s == CanState::error_passive ? 128 : 0);
      counters_.rec = 0;
    }

    FakeBus* bus_{nullptr};
    std::uint8_t index_{0};
    bool attached_{true};
    bool tx_blocked_{false};
    bool lost_pending_{false};
    CanState state_{CanState::error_active};
    std::size_t before_loss_{0};
    std::size_t head_{0};
    std::size_t count_{0};
    std::size_t n_filters_{0};
    CanCounters counters_{};
    std::array<CanFrame, RxDepth> rx_{};
    std::array<CanFilter, MaxFilters> filters_{};
  };

  explicit FakeBus(std::uint64_t seed = 1) noexcept : rng_(seed) {
    for (std::size_t i = 0; i < Ports; ++i) {
      ports_[i].bus_ = this;
      ports_[i].index_ = static_cast<std::uint8_t>(i);
    }
  }
  FakeBus(const FakeBus&) = delete;             // ports point at their bus
  FakeBus& operator=(const FakeBus&) = delete;

  static constexpr std::size_t port_count = Ports;

  /// Port `i`. Precondition: i < Ports (checked: an out-of-range index yields port 0).
  [[nodiscard]] Port& port(std::size_t i) noexcept { return ports_[i < Ports ? i : 0]; }

  /// One bus step: deliver every frame due now (sent since the previous step, or
  /// delayed until now), then advance the step counter.
  void step() noexcept {
    std::array<std::uint16_t, InFlight> due;  // filled below (no zeroing per step)
    std::size_t n_due = 0;
    for (std::size_t i = 0; i < n_flight_; ++i) {
      if (flight_[i].due <= now_) due[n_due++] = static_cast<std::uint16_t>(i);
    }
    if (n_due >= 2 && rng_.chance(faults_.reorder_ppm)) {
      ++stats_.reordered_steps;
      for (std::size_t i = n_due - 1; i > 0; --i) {  // Fisher-Yates
        const std::size_t j = rng_.below(static_cast<std::uint32_t>(i + 1));
        const std::uint16_t t = due[i]; due[i] = due[j]; due[j] = t;
      }
    } else {
      for (std::size_t i = 1; i < n_due; ++i) {  // stable insertion sort by priority
        const std::uint16_t v = due[i];
        const Entry& e = flight_[v];
        const std::uint32_t k = arbitration_key(e.frame);
        std::size_t j = i;
        while (j > 0 && (arbitration_key(flight_[due[j - 1]].frame) > k ||
                         (arbitration_key(flight_[due[j - 1]].frame) == k && flight_[due[j - 1]].seq > e.seq))) {
          due[j] = due[j - 1];
          --j;
        }
        due[j] = v;
      }
    }
    // Copy the due entries out before delivering (delay faults add entries to flight_),
    // into a member buffer: a local array of InFlight entries was a 1.5 KB zeroing per
    // step. Then keep the rest in order, then deliver.
    for (std::size_t i = 0; i < n_due; ++i) batch_[i] = flight_[due[i]];
    std::size_t w = 0;
    for (std::size_t i = 0; i < n_flight_; ++i) {
      if (flight_[i].due > now_) flight_[w++] = flight_[i];
    }
    n_flight_ = w;
    for (std::size_t i = 0; i < n_due; ++i) dispatch(batch_[i]);
    ++now_;
  }

  /// Step until nothing is in flight or `max_steps` steps were made; returns the steps.
  std::size_t run_until_idle(std::size_t max_steps = 1000) noexcept {
    std::size_t n = 0;
    while (n_flight_ > 0 && n < max_steps) { step(); ++n; }
    return n;
  }

  /// Put a frame on the bus from a node that is not one of the ports (all ports
  /// receive it, with faults). Returns ok, tx_full, invalid_frame.
  [[nodiscard]] CanStatus inject(const CanFrame& frame) noexcept {
    if (!is_valid(frame)) return CanStatus::invalid_frame;
    return enqueue(frame, from_outside, to_all, now_) ? CanStatus::ok : CanStatus::tx_full;
  }

  [[nodiscard]] std::uint64_t step_count() const noexcept { return now_; }
  [[nodiscard]] std::size_t in_flight() const noexcept { return n_flight_; }

  void set_faults(const FaultConfig& f) noexcept {
    faults_ = f;
    if (faults_.delay_steps == 0) faults_.delay_steps = 1;
  }
  [[nodiscard]] const FaultConfig& faults() const noexcept { return faults_; }
  [[nodiscard]] const FaultStats& fault_stats() const noexcept { return stats_; }
  /// Restart the fault sequence (stats are cleared too).
  void reseed(std::uint64_t seed) noexcept { rng_.reseed(seed); stats_ = FaultStats{}; }

  /// Force port `i` into a state (TEC reads 0 / 128 / 256). Stays until forced again.
  void force_state(std::size_t i, CanState s) noexcept { port(i).set_state(s); }
  /// While blocked, port `i`'s send() returns tx_full.
  void set_tx_blocked(std::size_t i, bool blocked) noexcept { port(i).tx_blocked_ = blocked; }
  /// Unplug / replug port `i`: detached ports neither send (not_ready) nor receive.
  void detach(std::size_t i) noexcept { port(i).attached_ = false; }
  void attach(std::size_t i) noexcept { port(i).attached_ = true; }

 private:
  struct Entry {
    CanFrame frame{};
    std::uint64_t due{0};
    std::uint32_t seq{0};
    std::uint8_t sender{0};
    std::uint8_t target{0};
  };

  bool enqueue(const CanFrame& f, std::uint8_t sender, std::uint8_t target, std::uint64_t due) noexcept {
    if (n_flight_ == InFlight) return false;
    flight_[n_flight_++] = Entry{f, due, seq_++, sender, target};
    return true;
  }

  void dispatch(const Entry& e) noexcept {
    if (e.target != to_all) {  // a delayed copy: deliver as is
      Port& p = ports_[e.target];
      if (p.attached_ && p.state_ != CanState::bus_off) p.deliver(e.frame);
      return;
    }
    for (std::size_t r = 0; r < Ports; ++r) {
      if (r == e.sender) continue;
      Port& p = ports_[r];
      if (!p.attached_ || p.state_ == CanState::bus_off) continue;
      if (rng_.chance(faults_.drop_ppm)) { ++stats_.dropped; continue; }
      if (rng_.chance(faults_.delay_ppm) &&
          enqueue(e.frame, e.sender, static_cast<std::uint8_t>(r), now_ + faults_.delay_steps)) {
        ++stats_.delayed;
        continue;
      }
      CanFrame f = e.frame;
      if (rng_.chance(faults_.corrupt_ppm)) { corrupt(f); ++stats_.corrupted; }
      p.deliver(f);
      if (rng_.chance(faults_.duplicate_ppm)) { ++stats_.duplicated; p.deliver(f); }
    }
  }

  void corrupt(CanFrame& f) noexcept {
    if (rng_.below(4) == 0) {  // wrong length: any other value in 0..8
      const auto other = static_cast<std::uint8_t>(rng_.below(CanFrame::max_len));  // 0..7
      f.len = other >= f.len ? static_cast<std::uint8_t>(other + 1) : other;
      return;
    }
    if (f.len == 0) {
      const std::uint32_t bits = f.extended ? 29u : 11u;
      f.id ^= 1u << rng_.below(bits);
      return;
    }
    const std::uint32_t bit = rng_.below(static_cast<std::uint32_t>(f.len) * 8u);
    f.data[bit / 8u] = static_cast<std::uint8_t>(f.data[bit / 8u] ^ (1u << (bit % 8u)));
  }

  std::array<Port, Ports> ports_{};
  std::array<Entry, InFlight> flight_{};
  std::array<Entry, InFlight> batch_{};  // step()'s scratch
  std::size_t n_flight_{0};
  std::uint64_t now_{0};
  std::uint32_t seq_{0};
  FaultConfig faults_{};
  FaultStats stats_{};
  Prng rng_;
};

}  // namespace hal::fake
