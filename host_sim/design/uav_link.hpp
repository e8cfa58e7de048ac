// The UAV case over CAN (issue 11, docs/uav.md "Five firmware processes"): the pieces the
// multi-process demo (formation-uav-world, formation-uav-vehicle) and the in-process
// lockstep run (run_uav_lockstep, the batch runner's aircraft path) share.
//
//   world side:   sim::UavWorld: the aircraft (nonlinear 6-DOF or linear), their sensor
//                 frames per period, their AIR_CTRL frames in, RK4 over the period, the
//                 metrics and the trace (the same UavFormationResult as formation-uav);
//   vehicle side: uav_node_config() (the fnode::NodeConfig of aircraft i: the formation
//                 law, metre deviation scale), AirInput (the AIR_* frames of one aircraft
//                 collected into the autopilot's input) and AutopilotActuator, the
//                 hal::Actuator the node commands: it steps the firmware fa::Autopilot on
//                 (v_dot, omega) and sends AIR_CTRL on the io bus.
//
// Period k on the io bus (world -> vehicle i, seq = k mod 16): AIR_ATT, AIR_RATE,
// AIR_VEL, AIR_ALT, then SENSOR_POS and SENSOR_VEL (the node's position and ground
// velocity, last: a vehicle holding them holds the AIR frames too); then SYNC(k) on the
// formation bus; vehicle i answers STATE_DEV(k) (formation bus) and AIR_CTRL(k) (io).
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "autopilot/autopilot.hpp"
#include "design/uav_formation.hpp"
#include "hal/actuator.hpp"
#include "hal/can_frame.hpp"
#include "hal/can_port.hpp"
#include "node/node_config.hpp"
#include "protocol/aircraft_io.hpp"
#include "world/metrics.hpp"
#include "world/trim.hpp"

namespace design {

/// The vehicles of `opt` (paper_uav_vehicles() when opt.vehicles is empty).
std::vector<UavVehicleInit> uav_vehicles(const UavFormationOptions& opt);

/// Aircraft i's state at t = 0 (the same construction as run_uav_formation).
sim::AircraftState uav_initial_state(const UavFormationOptions& opt, const AutopilotDesign& apd, std::size_t i);

/// The node configuration of aircraft i (CAN id i + 1): lead and lead's lead from the
/// platoons, case-4 law with measured rates and heading0 = the initial course, the shared
/// reference x_r = V* t north, DevScale::metre() (+-256 m, +-32 m/s), the reference check.
/// Throws std::invalid_argument when the design or NodeConfig::validate() rejects it.
fnode::NodeConfig uav_node_config(const UavFormationOptions& opt, std::size_t i);

/// The AIR_* and SENSOR_* frames of aircraft `id` at `tick` for measurement `m` (air
/// data and ground track: design::measure) at north/east position and ground velocity.
void uav_sensor_frames(std::uint8_t id, std::uint32_t tick, const fa::AutopilotInput& m, double north, double east,
                       double vn, double ve, std::vector<hal::CanFrame>& out);

/// Vehicle side: the AIR_* frames of one aircraft collected into its autopilot input.
class AirInput {
 public:
  explicit AirInput(std::uint8_t id) : id_(id) {}
  /// Take an io-bus frame; AIR_ATT/RATE/VEL/ALT for this id are decoded (a malformed one
  /// is counted in rejected() and dropped), anything else is ignored (returns false).
  bool on_frame(const hal::CanFrame& f);
  /// All four frames of seq tick mod 16 are here.
  [[nodiscard]] bool has(std::uint32_t tick) const;
  /// The newest complete measurement (v_dot, omega zero); has(tick) says whether it is this tick's.
  [[nodiscard]] const fa::AutopilotInput& input() const { return in_; }
  [[nodiscard]] bool any() const { return complete_; }
  [[nodiscard]] std::uint32_t rejected() const { return rejected_; }

 private:
  void assemble();
  std::uint8_t id_;
  std::optional<proto::air::Attitude> att_;
  std::optional<proto::air::Rates> rates_;
  std::optional<proto::air::BodyVel> vel_;
  std::optional<proto::air::AltTrack> alt_;
  fa::AutopilotInput in_{};
  std::uint8_t seq_{0xFF};
  bool complete_{false};
  std::uint32_t rejected_{0};
};

/// The node's actuator on an aircraft: command() integrates the formation law's
/// (v_dot, omega) in the firmware autopilot, with the AirInput's measurement of the
/// command's tick, and sends AIR_CTRL(tick) on `io`. The autopilot's commands start at
/// the first measurement's speed and course.
class AutopilotActuator final : public hal::Actuator {
 public:
  AutopilotActuator(std::uint8_t id, const fa::AutopilotConfig& cfg, const AirInput& air, hal::CanPort& io);
  /// ok; busy when the io port's queue is full (the node retries); not_ready before the
  /// first measurement or when the port is down; fault on any other send error.
  hal::ActuatorStatus command(const hal::ActuatorCommand& cmd) noexcept override;
  [[nodiscard]] const fa::AutopilotOutput& last() const { return out_; }
  [[nodiscard]] std::uint32_t sent() const { return sent_; }
  /// Commands stepped without this tick's measurement (the previous one was used).
  [[nodiscard]] std::uint32_t stale_inputs() const { return stale_; }

 private:
  std::uint8_t id_;
  fa::Autopilot ap_;
  const AirInput& air_;
  hal::CanPort& io_;
  fa::AutopilotOutput out_{};
  hal::CanFrame pending_{};
  std::uint32_t pending_tick_{0};
  bool have_pending_{false};
  bool started_{false};
  std::uint32_t sent_{0}, stale_{0};
};

/// The world side of the demo: see the file comment.
class UavWorld {
 public:
  explicit UavWorld(const UavFormationOptions& opt);
  ~UavWorld();
  UavWorld(const UavWorld&) = delete;
  UavWorld& operator=(const UavWorld&) = delete;

  [[nodiscard]] std::size_t size() const { return n_; }
  [[nodiscard]] std::uint32_t tick() const { return tick_; }
  [[nodiscard]] long periods() const { return steps_; }  ///< duration * rate
  [[nodiscard]] double dt() const { return dt_; }
  /// Period `tick()`'s sensor frames of every aircraft (appended to `out`).
  void sensor_frames(std::vector<hal::CanFrame>& out) const;
  /// An io-bus frame from a vehicle: AIR_CTRL of this period sets that aircraft's
  /// controls (true); another period's is counted late, a malformed one rejected.
  bool on_io_frame(const hal::CanFrame& f);
  [[nodiscard]] bool command_fresh(std::size_t i) const { return fresh_[i]; }
  /// Trace row (every trace_every), metrics, RK4 over the period with the controls held
  /// (an aircraft without a fresh AIR_CTRL keeps its previous ones), tick + 1.
  void end_period();
  [[nodiscard]] UavFormationResult result() const;
  struct Counts {
    std::uint32_t controls_rx{0}, late{0}, rejected{0}, missed{0};
  };
  [[nodiscard]] const Counts& counts(std::size_t i) const { return counts_[i]; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::size_t n_{0};
  std::uint32_t tick_{0};
  long steps_{0};
  double dt_{0.01};
  std::vector<bool> fresh_;
  std::vector<Counts> counts_;
};

/// Five firmware nodes (fnode::VehicleNode + AutopilotActuator) and the UavWorld on
/// in-memory buses, in lockstep exactly as the multi-process demo: the same frames in
/// the same periods, so the same trace (the batch runner's aircraft path, and the
/// oracle of the multi-process run). Throws std::invalid_argument for a bad design.
UavFormationResult run_uav_lockstep(const UavFormationOptions& opt);

/// Monte Carlo over initial spreads (formation-uav --monte-carlo, formation-batch on an
/// aircraft scenario): `base` with every aircraft's start drawn afresh from its own
/// std::mt19937_64(seed): position error uniform in a disc of `radius` m around its
/// slot, speed trim +- `speed` m/s, heading +- `heading_deg` (uniform); no trace.
/// Run r of a study uses seed0 + r, so any run is reproduced from its seed alone.
struct UavSpread {
  double radius{50}, speed{2}, heading_deg{5};
};
UavFormationOptions uav_spread(const UavFormationOptions& base, std::uint64_t seed, const UavSpread& spread = {});

/// trace.csv and summary.json of a UAV run into `dir` (formation-uav's format; the
/// trace's command columns are empty when `commands` is false: the world of the
/// multi-process run does not see the autopilot's internal commands).
void write_uav_outputs(const std::string& dir, const std::string& name, const UavFormationOptions& opt,
                       const UavFormationResult& r, const std::string& autopilot, bool commands = true);

}  // namespace design
