// Run outputs shared by the world process and the double-precision model:
//  - trace.csv: one row per vehicle per (traced) control period;
//  - summary.json: the paper's metrics (Sec. VI.A) and run statistics.
// Column and field meanings are listed in docs/simulator.md.
#pragma once

#include <array>
#include <cstdint>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include "scenario/scenario.hpp"
#include "world/metrics.hpp"
#include "world/unicycle.hpp"

namespace sim {

/// One trace row. The world fills what it knows; extras default to 0.
struct TraceRow {
  double t{0};
  int id{0};
  UnicycleState state;
  UnicycleInput command;       ///< held over the period starting at t
  double xdot_est{0}, ydot_est{0};  ///< rate estimate (model only; the world writes 0)
  bool alive{true};
  bool saturated{false};
  bool command_fresh{true};    ///< the world received this tick's actuator frame
};

/// trace.csv writer. Columns:
/// t,id,x,y,psi,v,vdot_cmd,omega_cmd,ref_x,ref_y,slot_err_x,slot_err_y,lead_dist,
/// spacing_err,xdot_est,ydot_est,alive,saturated,fresh
class TraceWriter {
 public:
  /// Opens (truncates) `path`; throws std::runtime_error when it cannot.
  TraceWriter(const std::string& path, const scenario::Scenario& s);
  /// Write the rows of one period (all vehicles, any order). Positions of all vehicles
  /// at this t are needed for the spacing columns, hence a whole period at a time.
  void write_period(const std::vector<TraceRow>& rows);
  void flush() { out_.flush(); }
  static const char* header();

 private:
  std::ofstream out_;
  const scenario::Scenario& s_;
  std::vector<int> lead_;
  std::vector<double> desired_;
};

/// Per-vehicle bus statistics, filled by the world (zeros in the model).
struct FrameCounts {
  std::uint64_t sensor_tx{0};     ///< sensor frames the world sent to the vehicle
  std::uint64_t actuator_rx{0};   ///< actuator frames received from it and accepted
  std::uint64_t formation_tx{0};  ///< formation-bus frames seen from it
  std::uint64_t rejected{0};      ///< frames from it that failed decoding or checks
  std::uint64_t late{0};          ///< actuator frames of another period than the current one
                                  ///< (realtime: used, the latest command wins; lockstep: dropped)
  std::uint64_t missed{0};        ///< periods that ended without the vehicle's command for them
  /// The vehicle's own rejection counters (proto::Reject order), rebuilt from its STATUS
  /// frames on the formation bus (7 bits each: differences mod 128, exact below 128
  /// rejections of a reason per heartbeat interval); as of its last STATUS.
  std::array<std::uint64_t, 6> node_rejects{};
  std::array<std::uint8_t, 6> last_status_rejects{};
  bool status_seen{false};
  /// One STATUS of the vehicle (its 7-bit counters).
  void on_status(const std::array<std::uint8_t, 6>& wire) noexcept {
    for (std::size_t r = 0; r < wire.size(); ++r) {
      node_rejects[r] += status_seen ? static_cast<std::uint8_t>((wire[r] - last_status_rejects[r]) & 0x7Fu) : wire[r];
    }
    last_status_rejects = wire;
    status_seen = true;
  }
};

/// Accumulates the summary over a run and writes summary.json.
class RunSummary {
 public:
  explicit RunSummary(const scenario::Scenario& s);
  /// One period: positions and commands of all vehicles (file order).
  void observe(double t, const std::vector<UnicycleState>& states, const std::vector<UnicycleInput>& commands,
               const std::vector<bool>& alive);
  FrameCounts& frames(std::size_t vehicle_index) { return frames_.at(vehicle_index); }
  void set_died(std::size_t vehicle_index, double t, const std::string& why);
  void set_end(double t, const std::string& reason) { end_t_ = t, end_reason_ = reason; }
  void set_source(const std::string& source) { source_ = source; }

  [[nodiscard]] std::optional<double> convergence_time() const { return metrics_.convergence_time(); }
  [[nodiscard]] double min_separation() const { return metrics_.min_separation(); }
  [[nodiscard]] double max_abs_vdot() const { return max_vdot_; }
  [[nodiscard]] double max_abs_omega() const { return max_omega_; }
  [[nodiscard]] const FormationMetrics& metrics() const { return metrics_; }

  /// The JSON text (stable key order, 6 significant digits or more).
  [[nodiscard]] std::string json() const;
  /// Writes json() to `path`; throws std::runtime_error on I/O failure.
  void write(const std::string& path) const;

 private:
  const scenario::Scenario& s_;
  FormationMetrics metrics_;
  std::vector<double> desired_;
  double max_vdot_{0}, max_omega_{0};
  std::vector<double> max_vdot_i_, max_omega_i_;
  std::vector<UnicycleState> last_;
  double last_t_{0};
  std::vector<FrameCounts> frames_;
  std::vector<std::optional<double>> died_at_;
  std::vector<std::string> died_why_;
  double end_t_{0};
  std::string end_reason_{"duration"};
  std::string source_{"world"};
};

}  // namespace sim
