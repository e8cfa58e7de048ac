// PORT TEMPLATE: the bodies to fill in (docs/porting.md). Each stub returns the value the
// contract prescribes for "not there yet".
#include "port.hpp"

namespace myboard {

hal::CanStatus CanPortImpl::start() noexcept {
  // TODO: enable the controller's clock, configure pins, bit timing, filters (accept
  // all), leave init mode; every wait bounded (return timeout when it expires).
  started_ = false;
  return hal::CanStatus::not_ready;
}

hal::CanStatus CanPortImpl::send(const hal::CanFrame& frame) noexcept {
  if (!hal::is_valid(frame)) return hal::CanStatus::invalid_frame;
  if (!started_) {
    ++counters_.tx_errors;
    return hal::CanStatus::not_ready;
  }
  // TODO: bus-off -> bus_off; no free mailbox -> ++tx_would_block, tx_full; else load
  // the mailbox, request transmission, ++tx_frames, ok.
  return hal::CanStatus::io_error;
}

hal::CanStatus CanPortImpl::receive(hal::CanFrame&) noexcept {
  if (!started_) return hal::CanStatus::not_ready;
  // TODO: a lost-frame flag -> clear it, ++overruns, ++rx_lost, overrun (once per event);
  // a queued frame -> copy out, release it, ++rx_frames, ok; else empty.
  return hal::CanStatus::empty;
}

hal::CanStatus CanPortImpl::set_filters(std::span<const hal::CanFilter> filters) noexcept {
  if (filters.size() > filter_capacity()) return hal::CanStatus::too_many_filters;
  for (const hal::CanFilter& f : filters) {
    const std::uint32_t lim = f.extended ? hal::CanFrame::ext_id_mask : hal::CanFrame::std_id_mask;
    if ((f.id & ~lim) != 0u || (f.mask & ~lim) != 0u) return hal::CanStatus::invalid_argument;
  }
  if (!started_) return hal::CanStatus::not_ready;
  // TODO: program the hardware filters (the empty list accepts everything).
  return hal::CanStatus::ok;
}

hal::CanState CanPortImpl::state() const noexcept {
  // TODO: read the controller's error state.
  return hal::CanState::error_active;
}

bool PeriodTickImpl::start(std::uint32_t period_us) noexcept {
  // TODO: timer clock -> 1 MHz count, reload period_us - 1, update interrupt on.
  period_us_ = period_us;
  return false;
}

hal::TickStatus PeriodTickImpl::poll(hal::Tick&) noexcept {
  // TODO: compare the interrupt's count with the last reported one (see
  // firmware/board/stm32f405/board.cpp, Tim2Tick::poll).
  return hal::TickStatus::error;
}

hal::TickStatus PeriodTickImpl::wait(hal::Tick& out) noexcept {
  // TODO: cpsid i; poll; wfi; cpsie i (no lost wake-up), as Tim2Tick::wait.
  return poll(out);
}

hal::SensorStatus PositionSensorImpl::read(hal::PositionSample&) noexcept {
  // TODO: copy the newest sample: ok (new), stale (same as last time), fault.
  return hal::SensorStatus::no_data;
}

hal::ActuatorStatus ActuatorImpl::command(const hal::ActuatorCommand&) noexcept {
  // TODO: apply cmd.v_dot (or cmd.v) and cmd.omega to the drive; saturated when clipped.
  return hal::ActuatorStatus::not_ready;
}

}  // namespace myboard
