#include "world/metrics.hpp"

#include <cmath>
#include <stdexcept>

namespace sim {

FormationMetrics::FormationMetrics(std::vector<int> lead, std::vector<double> desired, double tolerance)
    : lead_(std::move(lead)), desired_(std::move(desired)), tol_(tolerance), spacing_err_(lead_.size(), 0.0) {
  if (desired_.size() != lead_.size()) throw std::invalid_argument("FormationMetrics: lead and desired sizes differ");
  for (std::size_t i = 0; i < lead_.size(); ++i) {
    if (lead_[i] >= static_cast<int>(lead_.size())) throw std::invalid_argument("FormationMetrics: lead index out of range");
  }
}

void FormationMetrics::set_lead(std::size_t i, int lead, double desired) {
  if (i >= lead_.size() || lead >= static_cast<int>(lead_.size()) || lead == static_cast<int>(i)) {
    throw std::invalid_argument("FormationMetrics::set_lead: index out of range");
  }
  lead_[i] = lead;
  desired_[i] = desired;
  if (lead < 0) spacing_err_[i] = 0;
}

void FormationMetrics::observe(double t, const std::vector<Vec2>& p) {
  if (p.size() != lead_.size()) throw std::invalid_argument("FormationMetrics::observe: wrong number of positions");
  ++samples_;
  bool inside = true;
  worst_rel_ = 0;
  // A pair whose squared distance is clearly above the minimum so far cannot lower it:
  // dx^2 + dy^2 is within a few ulps of hypot^2 (relative 1e-15), so with a margin of
  // 1e-9 the skipped pairs are exactly those for which hypot(dx, dy) >= min_sep_; the
  // minimum and its time come out bit for bit as with a hypot per pair (NaN and inf
  // distances fail the test and take the hypot). Saves most of the hypot calls once
  // the formation holds its spacing.
  const double skip_above = min_sep_ * min_sep_ * (1.0 + 1e-9);
  for (std::size_t i = 0; i < p.size(); ++i) {
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      const double dx = p[i].x - p[j].x, dy = p[i].y - p[j].y;
      if (dx * dx + dy * dy > skip_above) continue;
      const double d = std::hypot(dx, dy);
      if (d < min_sep_) {
        min_sep_ = d;
        min_sep_t_ = t;
      }
    }
    if (lead_[i] < 0) continue;
    const Vec2 q = p[static_cast<std::size_t>(lead_[i])];
    const double err = std::hypot(p[i].x - q.x, p[i].y - q.y) - desired_[i];
    spacing_err_[i] = err;
    const double rel = desired_[i] > 0 ? std::fabs(err) / desired_[i] : std::fabs(err);
    if (rel > worst_rel_) worst_rel_ = rel;
    if (rel > tol_) inside = false;
  }
  if (!inside) {
    inside_since_.reset();
  } else if (!inside_since_) {
    inside_since_ = t;
  }
}

}  // namespace sim
