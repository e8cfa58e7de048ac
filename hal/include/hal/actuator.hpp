// Actuator: the node hands one command per control period to the vehicle's drive.
//
// The paper's unicycle (Eq. 1) takes the acceleration along the heading v_dot and the
// turn rate omega; some drives take a speed set-point v instead of v_dot. The command
// says which one it carries. Same conventions as CanPort: protected non-virtual
// destructor, implementations `final`, noexcept, no heap.
#pragma once

#include <cstdint>

#include "fixed/fixed.hpp"

namespace hal {

enum class ActuatorStatus : std::uint8_t {
  ok = 0,       ///< command accepted as given
  saturated,    ///< accepted, but clipped to the drive's limits
  unsupported,  ///< this drive does not accept the command's mode: nothing applied
  not_ready,    ///< the drive is not armed / not connected: nothing applied
  busy,         ///< transmit path full (e.g. CAN tx_full): retry in the same period
  fault,        ///< the drive reports a failure: nothing applied
};

[[nodiscard]] constexpr const char* to_string(ActuatorStatus s) noexcept {
  switch (s) {
    case ActuatorStatus::ok: return "ok";
    case ActuatorStatus::saturated: return "saturated";
    case ActuatorStatus::unsupported: return "unsupported";
    case ActuatorStatus::not_ready: return "not_ready";
    case ActuatorStatus::busy: return "busy";
    case ActuatorStatus::fault: return "fault";
  }
  return "?";
}

struct ActuatorCommand {
  enum class Mode : std::uint8_t {
    accel_rate = 0,  ///< v_dot and omega (the paper's inputs)
    speed_rate,      ///< v and omega
  };
  Mode mode{Mode::accel_rate};
  fx::Accel v_dot{};  ///< along-heading acceleration, Q15.16 (mode accel_rate)
  fx::Vel v{};        ///< speed set-point, Q15.16 (mode speed_rate)
  fx::Rate omega{};   ///< turn rate, rad/s, Q7.24 (both modes)
  std::uint32_t tick{0};  ///< control-period number that produced the command

  friend constexpr bool operator==(const ActuatorCommand&, const ActuatorCommand&) = default;
};

class Actuator {
 public:
  Actuator(const Actuator&) = delete;
  Actuator& operator=(const Actuator&) = delete;

  /// Apply `cmd` (copied). Returns one ActuatorStatus; never blocks. Cost: O(1)
  /// (a register write, or one CAN send for a drive on the bus).
  [[nodiscard]] virtual ActuatorStatus command(const ActuatorCommand& cmd) noexcept = 0;

 protected:
  Actuator() noexcept = default;
  ~Actuator() = default;
};

}  // namespace hal
