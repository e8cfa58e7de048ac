// Flatness transform: see flatness.hpp and docs/control.md, "Flatness transform".
#include "control/flatness.hpp"

#include "control/flatness_inline.hpp"
#include "fixed/fixed_math.hpp"

namespace fc {

RsqrtNorm rsqrt_norm(std::uint64_t X) noexcept { return flat_detail::rsqrt_norm_inline(X); }

InvSqrt inv_sqrt_q32(std::uint64_t X) noexcept {
  const fx::MantExp m = fx::rsqrt(X == 0 ? 1u : X, 32);
  return InvSqrt{static_cast<std::int64_t>(m.mant), static_cast<int>(m.exp) + 45};
}

TransformResult FlatnessTransform::step(fx::Accel u, fx::Accel w, fx::Vel vx, fx::Vel vy) noexcept {
  return step_inline(u, w, vx, vy);
}

void FlatnessTransform::effective_input(const TransformResult& r, fx::Accel& u, fx::Accel& w) noexcept {
  effective_input_inline(r, u, w);
}

}  // namespace fc
