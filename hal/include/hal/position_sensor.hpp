// Position sensor: the node reads its own absolute position (and, when the sensor
// provides it, velocity) once per control period.
//
// Implementations: a GNSS/odometry driver on a target, a sensor port fed by the
// simulator's world process over CAN, a scripted fake in unit tests. Same conventions as
// CanPort: protected non-virtual destructor, implementations `final`, noexcept, no heap.
#pragma once

#include <cstdint>

#include "fixed/fixed.hpp"

namespace hal {

enum class SensorStatus : std::uint8_t {
  ok = 0,   ///< a sample newer than the previous read() is returned
  stale,    ///< no new sample since the previous read(); the previous one is returned again
  no_data,  ///< no sample has ever been received: `out` untouched
  fault,    ///< the sensor reports a failure (lost fix, checksum, timeout): `out` untouched
};

[[nodiscard]] constexpr const char* to_string(SensorStatus s) noexcept {
  switch (s) {
    case SensorStatus::ok: return "ok";
    case SensorStatus::stale: return "stale";
    case SensorStatus::no_data: return "no_data";
    case SensorStatus::fault: return "fault";
  }
  return "?";
}

/// One position fix, in the formation's inertial frame and units.
struct PositionSample {
  fx::Pos x{};                ///< absolute position, Q31.32
  fx::Pos y{};
  fx::Vel vx{};               ///< velocity, Q15.16, meaningful only when velocity_valid
  fx::Vel vy{};
  bool velocity_valid{false}; ///< the sensor measured velocity too (else vx, vy are 0)
  std::uint32_t tick{0};      ///< control-period number the sample belongs to (lockstep),
                              ///< or the period during which it arrived (real time)
  std::uint64_t timestamp_us{0};  ///< when it was measured, in the node Clock's time base

  friend constexpr bool operator==(const PositionSample&, const PositionSample&) = default;
};

class PositionSensor {
 public:
  PositionSensor(const PositionSensor&) = delete;
  PositionSensor& operator=(const PositionSensor&) = delete;

  /// Latest sample, without blocking. Returns ok / stale (sample written) or no_data /
  /// fault (`out` untouched). Cost: O(1) (copies a buffered sample; any frame
  /// parsing happens where the sample arrives).
  [[nodiscard]] virtual SensorStatus read(PositionSample& out) noexcept = 0;

 protected:
  PositionSensor() noexcept = default;
  ~PositionSensor() = default;
};

}  // namespace hal
