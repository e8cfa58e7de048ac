// A generic Cortex-M0+ part without a CAN controller the project drives (8 MHz core
// clock assumed): the port below reports not_ready for everything, so the node runs its
// law on the local sensor and counts every failed send, exactly as on a board whose bus
// is down. A real M0+ board puts its CAN driver here (docs/porting.md).
#include <cstdint>

#include "boards/board.hpp"

namespace {

class NoBus final : public hal::CanPort {
 public:
  NoBus() noexcept = default;
  [[nodiscard]] hal::CanStatus send(const hal::CanFrame& f) noexcept override {
    if (!hal::is_valid(f)) return hal::CanStatus::invalid_frame;
    ++counters_.tx_errors;
    return hal::CanStatus::not_ready;
  }
  [[nodiscard]] hal::CanStatus receive(hal::CanFrame&) noexcept override { return hal::CanStatus::not_ready; }
  [[nodiscard]] hal::CanStatus set_filters(std::span<const hal::CanFilter> f) noexcept override {
    return f.size() > 1 ? hal::CanStatus::too_many_filters : hal::CanStatus::not_ready;
  }
  [[nodiscard]] std::size_t filter_capacity() const noexcept override { return 1; }
  [[nodiscard]] hal::CanState state() const noexcept override { return hal::CanState::error_active; }
  [[nodiscard]] hal::CanCounters counters() const noexcept override { return counters_; }

 private:
  hal::CanCounters counters_{};
};

NoBus g_bus{};

}  // namespace

namespace board {

std::uint32_t core_hz() noexcept { return 8'000'000; }
hal::CanPort& can_port() noexcept { return g_bus; }
hal::CanStatus can_start() noexcept { return hal::CanStatus::not_ready; }

}  // namespace board
