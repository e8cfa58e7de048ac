// Golden-vector ops for firmware/autopilot: the NZSP-LQR autopilot's step with the
// Aerosonde configuration the host design produced (firmware/autopilot/aerosonde_config.hpp).
//  - "Autopilot aircraft loop": recorded along a closed loop on the host, the nonlinear
//    six-degree-of-freedom Aerosonde (host_sim/world/aircraft.hpp) flown by the op's own
//    autopilot with formation-like speed and turn-rate commands
//    (tests/target/gen/golden_drivers.hpp);
//  - "Autopilot::step random": independent random inputs (mostly saturating: limits,
//    clamps and wrapping).
#pragma once

#include <cstdint>

#include "autopilot/aerosonde_config.hpp"
#include "autopilot/autopilot.hpp"
#include "fixed/fixed.hpp"
#include "golden/golden.hpp"

template <>
struct golden::Codec<fa::AutopilotInput>
    : golden::Fields<&fa::AutopilotInput::u, &fa::AutopilotInput::v, &fa::AutopilotInput::w, &fa::AutopilotInput::p,
                     &fa::AutopilotInput::q, &fa::AutopilotInput::r, &fa::AutopilotInput::phi,
                     &fa::AutopilotInput::theta, &fa::AutopilotInput::psi, &fa::AutopilotInput::h,
                     &fa::AutopilotInput::speed, &fa::AutopilotInput::course, &fa::AutopilotInput::v_dot,
                     &fa::AutopilotInput::omega> {};
template <>
struct golden::Codec<fa::AutopilotOutput>
    : golden::Fields<&fa::AutopilotOutput::surface, &fa::AutopilotOutput::throttle, &fa::AutopilotOutput::v_cmd,
                     &fa::AutopilotOutput::psi_cmd, &fa::AutopilotOutput::flags> {};

namespace golden::autopilot {

inline constexpr fa::AutopilotConfig kConfig = fa::aerosonde_autopilot_config();

struct Fixtures {
  static inline fa::Autopilot ap{};
  static void reset() noexcept { static_cast<void>(ap.configure(kConfig)); }
  static fa::AutopilotOutput step(fa::AutopilotInput in) noexcept { return ap.step(in); }
};

}  // namespace golden::autopilot

namespace golden {

// clang-format off
inline constexpr SeqOp kAutopilotSeq[] = {
    seq_all<&autopilot::Fixtures::step, &autopilot::Fixtures::reset, Dom::kMag>("Autopilot aircraft loop"),
    seq_all<&autopilot::Fixtures::step, &autopilot::Fixtures::reset, Dom::kMag>("Autopilot::step random"),
};
// clang-format on

inline constexpr Group kAutopilotGroup{"autopilot", nullptr, 0, kAutopilotSeq,
                                       sizeof(kAutopilotSeq) / sizeof(kAutopilotSeq[0])};

}  // namespace golden
