// The live view of a formation bus (formation-monitor): every frame decoded with the
// project's protocol (firmware/protocol), folded into one row per vehicle, and the bus
// as a whole. Host only; time is whatever the source gives (a socket's receive time or
// a candump log's stamps), in seconds.
//
// Per vehicle: the last STATUS (mode, law, faults, CAN state) and the rejection counts it
// carries, accumulated from their modulo-128 wire values; the last STATE_DEV (deviation
// from the slot, i.e. the spacing error the follower law drives to zero, and its rate);
// STATE_DEV frames per second over the last second; the age of its last frame. Bus: frames
// and bits in the last second against the bit rate (worst-case stuffing), frames that no
// decoder takes (counted per reason, never dropped silently).
#pragma once

#include <array>
#include <cstdint>
#include <deque>
#include <map>
#include <optional>
#include <string>
#include <string_view>

#include "hal/can_frame.hpp"
#include "protocol/messages.hpp"

namespace monitor {

struct VehicleRow {
  std::uint8_t id{0};
  // From STATUS
  bool has_status{false};
  proto::Mode mode{proto::Mode::init};
  proto::Law law{proto::Law::full_state};
  std::uint8_t faults{0};
  proto::CanState can_state{proto::CanState::error_active};
  std::array<std::uint64_t, proto::reject_count> rejects{};  ///< accumulated since the first STATUS
  std::array<std::uint8_t, proto::reject_count> rejects_wire{};
  // From STATE_DEV
  bool has_state{false};
  double dx{0}, dy{0}, dvx{0}, dvy{0};  ///< units, units per time unit
  bool has_velocity{false};
  // Frame bookkeeping
  std::uint64_t state_frames{0}, status_frames{0}, other_frames{0};
  double last_frame_t{0};
  std::deque<double> state_times;  ///< STATE_DEV receive times in the last second

  [[nodiscard]] double spacing_error() const;  ///< |(dx, dy)|
  [[nodiscard]] std::uint64_t rejects_total() const;
};

/// Bits of a classical CAN data frame with an 11-bit identifier and n data bytes, with
/// the worst-case stuff bits: 47 + 8 n + floor((34 + 8 n - 1) / 4).
[[nodiscard]] unsigned frame_bits(const hal::CanFrame& f);

class FleetView {
 public:
  FleetView(proto::DevScale scale, double bitrate_bps);

  /// Fold one frame received at time t (seconds) on bus `bus` (an interface name; the
  /// load is reported per bus) into the view.
  void ingest(double t, const hal::CanFrame& f, const std::string& bus = "bus");

  /// The table as text at time `now`: one header, one row per vehicle seen, the bus line.
  /// With ansi, the terminal is cleared first (a live refresh).
  [[nodiscard]] std::string render(double now, bool ansi) const;

  [[nodiscard]] const std::map<std::uint8_t, VehicleRow>& vehicles() const { return vehicles_; }
  [[nodiscard]] std::uint64_t frames() const { return frames_; }
  [[nodiscard]] std::uint64_t undecoded() const { return undecoded_; }
  /// Share of the bit rate used on `bus` by the frames of the last second before `now`.
  [[nodiscard]] double bus_load(double now, const std::string& bus = "bus") const;
  [[nodiscard]] std::uint32_t last_sync_tick() const { return last_sync_; }

 private:
  void expire(double now, const std::string& bus) const;

  proto::DevScale scale_;
  double bitrate_;
  std::map<std::uint8_t, VehicleRow> vehicles_;
  std::uint64_t frames_{0}, undecoded_{0}, syncs_{0};
  std::uint32_t last_sync_{0};
  std::map<std::string, std::uint64_t> undecoded_by_reason_;
  mutable std::map<std::string, std::deque<std::pair<double, unsigned>>> windows_;  ///< per bus: (time, bits) of the last second
};

/// One line of a candump log (`candump -l` / `-L`: "(1700000000.123456) vcan0 123#0011...",
/// or with `##` for CAN FD, which is rejected): the time and the frame, or an error
/// message naming what is wrong.
struct LogLine {
  double t{0};
  std::string iface;
  hal::CanFrame frame{};
};
[[nodiscard]] std::optional<LogLine> parse_candump_line(std::string_view line, std::string& error);

}  // namespace monitor
