// HAL conformance checks a port runs on its own hardware, in QEMU or on the host
// (docs/porting.md, "Checking a port"): the contracts of hal::CanPort and
// hal::PeriodTick (hal/include/hal) as executable checks. Target code rules: no heap, no
// exceptions, no test framework; a result value names the first failed check, so a board
// image can print it (semihosting, UART) or keep it for a debugger.
//
//   hal::conformance::Result r = hal::conformance::check_can_port_pair(a, b, settle, &ctx);
//   if (!r.ok()) { print(r.first_failure); }
//
// The CAN checks need two ports on one bus with nothing else talking (two controllers
// of the board on one transceiver pair, the board and a PC adapter that echoes nothing,
// two FakeBus ports), both started and with the accept-all filter list. They send at most
// 16 frames, each followed by `settle` (FakeBus::step(), or a wait long enough for one
// frame on a real bus: ~250 us at 500 kbit/s). They leave both ports with the empty
// (accept-all) filter list.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "hal/can_frame.hpp"
#include "hal/can_port.hpp"
#include "hal/clock.hpp"

namespace hal::conformance {

/// Checks run and failed, and the first failure (a static string naming the clause).
struct Result {
  std::uint32_t checks{0};
  std::uint32_t failures{0};
  const char* first_failure{nullptr};
  [[nodiscard]] constexpr bool ok() const noexcept { return failures == 0 && checks > 0; }

  constexpr void expect(bool cond, const char* what) noexcept {
    ++checks;
    if (cond) return;
    if (failures == 0) first_failure = what;
    ++failures;
  }
};

/// Lets the frames sent so far reach the other port (see the file comment).
using Settle = void (*)(void* ctx) noexcept;

namespace detail {

[[nodiscard]] inline CanFrame frame(std::uint32_t id, std::uint8_t len, bool extended = false) noexcept {
  CanFrame f{};
  f.id = id;
  f.len = len;
  f.extended = extended;
  for (std::uint8_t i = 0; i < len; ++i) f.data[i] = static_cast<std::uint8_t>(0xA0u + 7u * i + len);
  return f;
}

// Send `f` from `tx`, settle, and expect `rx` to hand out exactly `f` and then nothing.
inline void one_way(Result& r, CanPort& tx, CanPort& rx, const CanFrame& f, Settle settle, void* ctx,
                    const char* what_sent, const char* what_received) noexcept {
  r.expect(tx.send(f) == CanStatus::ok, what_sent);
  settle(ctx);
  CanFrame got{};
  r.expect(rx.receive(got) == CanStatus::ok && got == f, what_received);
  r.expect(rx.receive(got) == CanStatus::empty, "receive: one frame sent, one frame received");
}

// Send `f`, settle, expect `rx` to get nothing (filtered out).
inline void filtered_out(Result& r, CanPort& tx, CanPort& rx, const CanFrame& f, Settle settle, void* ctx,
                         const char* what) noexcept {
  r.expect(tx.send(f) == CanStatus::ok, "send: a valid frame is accepted");
  settle(ctx);
  CanFrame got{};
  r.expect(rx.receive(got) == CanStatus::empty, what);
}

}  // namespace detail

/// The CanPort contract on ports `a` and `b` of one bus (see the file comment).
[[nodiscard]] inline Result check_can_port_pair(CanPort& a, CanPort& b, Settle settle, void* ctx) noexcept {
  Result r{};
  using detail::frame;
  r.expect(a.filter_capacity() >= 1 && b.filter_capacity() >= 1, "filter_capacity() >= 1");
  r.expect(a.state() == CanState::error_active && b.state() == CanState::error_active,
           "state(): error_active on a healthy bus");

  // Nothing queued: empty, and `out` untouched.
  CanFrame sentinel = frame(0x7FF, 8);
  const CanFrame before = sentinel;
  r.expect(b.receive(sentinel) == CanStatus::empty && sentinel == before, "receive: empty leaves out untouched");

  // Malformed frames are refused and not counted as sent.
  const std::uint32_t tx0 = a.counters().tx_frames;
  CanFrame bad = frame(0x100, 8);
  bad.len = 9;
  r.expect(a.send(bad) == CanStatus::invalid_frame, "send: len > 8 is invalid_frame");
  r.expect(a.send(frame(0x800, 1)) == CanStatus::invalid_frame, "send: 11-bit id above 0x7FF is invalid_frame");
  r.expect(a.send(frame(0x20000000u, 1, true)) == CanStatus::invalid_frame, "send: 29-bit id above 0x1FFFFFFF is invalid_frame");
  r.expect(a.counters().tx_frames == tx0, "counters: an invalid frame is not counted in tx_frames");

  // Delivery both ways, content exact, own frames not echoed, counters.
  const std::uint32_t rx0 = b.counters().rx_frames;
  detail::one_way(r, a, b, frame(0x123, 8), settle, ctx, "send: ok", "receive: the 8-byte standard frame, exact");
  detail::one_way(r, a, b, frame(0x1ABCDEu, 0, true), settle, ctx, "send: ok", "receive: the empty extended frame, exact");
  detail::one_way(r, a, b, frame(0x124, 3), settle, ctx, "send: ok", "receive: the 3-byte frame, exact");
  detail::one_way(r, b, a, frame(0x42, 5), settle, ctx, "send: ok (other direction)", "receive: other direction, exact");
  CanFrame got{};
  r.expect(b.receive(got) == CanStatus::empty, "receive: a port never receives its own frames");
  r.expect(a.counters().tx_frames == tx0 + 3, "counters: tx_frames counts frames sent ok");
  r.expect(b.counters().rx_frames == rx0 + 3, "counters: rx_frames counts frames received ok");

  // Filters.
  std::array<CanFilter, 65> many{};
  if (b.filter_capacity() < many.size()) {
    r.expect(b.set_filters(std::span<const CanFilter>(many.data(), b.filter_capacity() + 1)) == CanStatus::too_many_filters,
             "set_filters: more than filter_capacity() is too_many_filters");
  }
  const CanFilter bad_mask[] = {{0x100, 0x800, false}};
  r.expect(b.set_filters(bad_mask) == CanStatus::invalid_argument, "set_filters: a mask outside 11 bits is invalid_argument");
  // The refused lists changed nothing: still accept-all.
  detail::one_way(r, a, b, frame(0x555, 1), settle, ctx, "send: ok", "set_filters: a refused list keeps the old filters");
  const CanFilter only_12x[] = {{0x120, 0x7F0, false}};
  r.expect(b.set_filters(only_12x) == CanStatus::ok, "set_filters: one filter is ok");
  detail::one_way(r, a, b, frame(0x12F, 2), settle, ctx, "send: ok", "filters: a matching frame passes");
  detail::filtered_out(r, a, b, frame(0x223, 2), settle, ctx, "filters: a non-matching frame is not received");
  detail::filtered_out(r, a, b, frame(0x123, 2, true), settle, ctx,
                       "filters: the format is compared (29-bit 0x123 does not pass an 11-bit filter)");
  r.expect(b.set_filters({}) == CanStatus::ok, "set_filters: the empty list is ok");
  detail::one_way(r, a, b, frame(0x7FF, 1), settle, ctx, "send: ok", "filters: the empty list accepts every frame");
  return r;
}

/// The PeriodTick contract on a running real-time tick (its period long against this
/// code: a few hundred microseconds or more): period_us() > 0, successive wait()s report
/// increasing numbers, start_us = number x period_us apart, `missed` consistent with the
/// numbers, and poll() right after a wait() is not_yet. Runs `periods` + 1 periods.
[[nodiscard]] inline Result check_period_tick(PeriodTick& tick, std::uint32_t periods = 3) noexcept {
  Result r{};
  r.expect(tick.period_us() > 0, "period_us() > 0");
  Tick prev{};
  r.expect(tick.wait(prev) == TickStatus::new_period, "wait(): new_period");
  for (std::uint32_t i = 0; i < periods; ++i) {
    Tick t{};
    Tick untouched = prev;
    r.expect(tick.poll(untouched) == TickStatus::not_yet, "poll() right after a period: not_yet");
    r.expect(untouched.number == prev.number && untouched.start_us == prev.start_us && untouched.missed == prev.missed,
             "poll(): not_yet leaves the Tick untouched");
    r.expect(tick.wait(t) == TickStatus::new_period, "wait(): new_period");
    r.expect(t.number > prev.number, "Tick::number increases");
    r.expect(t.missed == t.number - prev.number - 1u, "Tick::missed = periods skipped");
    r.expect(t.start_us - prev.start_us == static_cast<std::uint64_t>(t.number - prev.number) * tick.period_us(),
             "Tick::start_us advances by period_us() per period");
    prev = t;
  }
  return r;
}

}  // namespace hal::conformance
