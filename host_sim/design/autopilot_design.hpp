// Host design of the aircraft's inner loop (issue 11, docs/uav.md "Autopilot"): a
// discrete nonzero-set-point (NZSP) LQR with integral action on the design model of
// world/trim.hpp (states [u v w p q r phi theta psi h], inputs [de da dr dt]).
//  - commanded outputs y = [V, psi, v, h] (airspeed/ground speed, heading, body-y
//    velocity, altitude): the paper's speed and heading, its zero body-y velocity, and
//    altitude as the fourth (the paper names none; docs/uav.md);
//  - plant discretised with a zero-order hold at the autopilot rate (matrix
//    exponential), augmented with the output integrators xi[k+1] = xi[k] + T (y - y*);
//  - discrete algebraic Riccati equation by the structured doubling algorithm;
//  - set point [x*; u*] = [[A, B], [C, 0]]^-1 [0; y*] = [X12; X22] y*;
//  - the law  du = X22 y* - Kx (x - X12 y*) - Kxi xi  (psi error wrapped),
//    i.e.      du = N y* - Kx x - Kxi xi,  N = X22 + Kx X12.
// AutopilotDouble is that law in double precision: the oracle of the fixed-point
// firmware autopilot (firmware/autopilot) and the inner loop of host-only runs.
#pragma once

#include <Eigen/Dense>
#include <array>
#include <string>

#include "autopilot/autopilot.hpp"
#include "world/trim.hpp"

namespace design {

/// Output order of the NZSP.
enum OutputIndex : int { yV = 0, yPsi, ySide, yH };

/// Zero-order-hold discretisation of x' = A x + B u at period T (matrix exponential).
void c2d_zoh(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, double T, Eigen::MatrixXd& Ad, Eigen::MatrixXd& Bd);

/// Stabilising solution of P = Q + A'PA - A'PB (R + B'PB)^-1 B'PA (structured doubling
/// algorithm; throws std::runtime_error if it does not converge).
Eigen::MatrixXd dare(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
                     const Eigen::MatrixXd& R);
/// The Riccati residual of P (max abs entry), relative to max(|P|, 1).
double dare_residual(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
                     const Eigen::MatrixXd& R, const Eigen::MatrixXd& P);

/// Weights of the LQR (diagonals) and the limits the firmware applies.
struct AutopilotWeights {
  // states [u v w p q r phi theta psi h]
  std::array<double, 10> q_x{0.5, 1.0, 0.5, 0.1, 0.1, 0.1, 1.0, 1.0, 2.0, 0.05};
  // integrators of [V, psi, v, h] errors
  std::array<double, 4> q_xi{0.05, 0.5, 0.1, 0.005};
  // inputs [de da dr dt]
  std::array<double, 4> r_u{20.0, 20.0, 20.0, 10.0};
};

struct AutopilotLimits {
  double surface_max{0.5236};   ///< |de|, |da|, |dr| <= 30 deg (docs/uav.md)
  double throttle_min{0.0}, throttle_max{1.0};
  double v_cmd_min{18.0}, v_cmd_max{32.0};  ///< commanded-speed clamp (m/s)
  std::array<double, 4> xi_max{20.0, 5.0, 20.0, 50.0};  ///< integrator clamps (output units x s)
};

struct AutopilotDesign {
  double rate_hz{100};
  sim::Trim trim;
  sim::DesignModel model;                 ///< continuous perturbation model
  Eigen::Matrix<double, 4, 10> C;         ///< commanded outputs
  Eigen::Matrix<double, 10, 10> Ad;
  Eigen::Matrix<double, 10, 4> Bd;
  Eigen::Matrix<double, 14, 14> Aaug;     ///< [[Ad, 0], [T C, I]]
  Eigen::Matrix<double, 14, 4> Baug;      ///< [[Bd], [0]]
  Eigen::Matrix<double, 14, 14> Qaug;
  Eigen::Matrix<double, 4, 4> R;
  Eigen::Matrix<double, 14, 14> P;        ///< Riccati solution
  Eigen::Matrix<double, 4, 10> Kx;
  Eigen::Matrix<double, 4, 4> Kxi;
  Eigen::Matrix<double, 10, 4> X12;
  Eigen::Matrix<double, 4, 4> X22;
  Eigen::Matrix<double, 4, 4> N;          ///< X22 + Kx X12 (its psi column equals Kx's)
  AutopilotWeights weights;
  AutopilotLimits limits;
  /// Closed-loop eigenvalues of Aaug - Baug [Kx Kxi] (discrete).
  [[nodiscard]] Eigen::VectorXcd closed_loop_eigenvalues() const;
};

/// Trim at Va (gamma = 0, altitude h), linearise, and design at rate_hz.
AutopilotDesign design_autopilot(const sim::AircraftParams& p, double Va = 25.0, double h = 100.0,
                                 double rate_hz = 100.0, const AutopilotWeights& w = {},
                                 const AutopilotLimits& lim = {});

/// What the autopilot measures (double precision; the firmware's AutopilotInput).
struct AutopilotMeasurement {
  double u{0}, v{0}, w{0}, p{0}, q{0}, r{0}, phi{0}, theta{0}, psi{0}, h{0};
  double speed{0};   ///< horizontal ground speed (m/s): the formation's v
  double course{0};  ///< direction of the ground velocity (rad): the formation's psi
};
/// The measurement of a full aircraft state (no sensor errors). u, v, w are the
/// air-relative body velocity (air data: Va, alpha, beta), so that "zero body-y
/// velocity" is zero sideslip also in a wind; speed and course are over the ground.
AutopilotMeasurement measure(const sim::AircraftState& x, const Eigen::Vector3d& wind_ned = Eigen::Vector3d::Zero());

/// The law of the header in double precision (the firmware autopilot's oracle).
class AutopilotDouble {
 public:
  explicit AutopilotDouble(const AutopilotDesign& d) : d_(d) {}
  /// Commands start at the given speed and course, altitude command at the trim.
  void reset(double v_cmd, double psi_cmd);
  /// One period: integrate (v_dot, omega) into the commands, then the NZSP-PI law.
  sim::Controls step(const AutopilotMeasurement& m, double v_dot, double omega);
  [[nodiscard]] double v_cmd() const { return v_cmd_; }
  [[nodiscard]] double psi_cmd() const { return psi_cmd_; }
  [[nodiscard]] const Eigen::Vector4d& integrators() const { return xi_; }
  /// Which of [de da dr dt] were clamped at the last step (bit i).
  [[nodiscard]] unsigned saturated() const { return sat_; }

 private:
  AutopilotDesign d_;
  double v_cmd_{0}, psi_cmd_{0};
  Eigen::Vector4d xi_{Eigen::Vector4d::Zero()};
  unsigned sat_{0};
};

/// Host conversions between the double measurement and the firmware's input/output.
fa::AutopilotInput to_fixed(const AutopilotMeasurement& m, double v_dot, double omega);
/// The measurement a fixed-point input stands for (exact: every format converts to double).
AutopilotMeasurement from_fixed(const fa::AutopilotInput& in);
sim::Controls to_controls(const fa::AutopilotOutput& out);

/// The firmware configuration of a design (fixed point; throws std::invalid_argument
/// if a value does not fit or fa::AutopilotConfig::validate() fails).
fa::AutopilotConfig make_autopilot_config(const AutopilotDesign& d);

/// A C++ header defining `[[nodiscard]] constexpr fa::AutopilotConfig <fn>() noexcept`
/// with the raw values of `c` (firmware/autopilot/aerosonde_config.hpp is this for the
/// default design; formation-autopilot-config writes it, test_autopilot_fixed keeps it
/// equal to the design).
std::string autopilot_config_header(const fa::AutopilotConfig& c, const std::string& fn, const std::string& comment);

}  // namespace design
