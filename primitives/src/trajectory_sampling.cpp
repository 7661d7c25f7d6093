#include "flatnav/primitives/trajectory_sampling.hpp"

#include <algorithm>
#include <cmath>

namespace flatnav {

PlanarState segment_state(const FlatConstants& k, const PlanarSegment& segment, double t_s) {
  const auto [x, y] = planar_jets(segment, t_s);
  return {from_flat(k, x), from_flat(k, y)};
}

TrajectorySample sample_at(const FlatConstants& k, const PlanarSegment& segment, double t_s, double start_time_s) {
  const auto [jx, jy] = planar_jets(segment, t_s);
  return {start_time_s + t_s,    from_flat(k, jx),           from_flat(k, jy),          ball_angle_rad(k, jx),
          ball_angle_rad(k, jy), torque_nonlinear_nm(k, jx), torque_nonlinear_nm(k, jy)};
}

long sample_count(const Chain& chain, double dt_s) {
  if (chain.segments.empty()) return 0;
  // The samples before the end are those at i dt_s < duration - dt_s / 1000 (a last step shorter
  // than that merges into the end): the first i past it, found from the quotient and checked by the
  // same products the samples' times are, so that rounding cannot move it.
  const double before_end_s = chain.duration_s() - dt_s * 1e-3;
  long i = std::max(0L, static_cast<long>(std::ceil(before_end_s / dt_s)) - 1);
  while (static_cast<double>(i) * dt_s < before_end_s) ++i;
  while (i > 0 && static_cast<double>(i - 1) * dt_s >= before_end_s) --i;
  return i + 1;
}

std::vector<TrajectorySample> sample_trajectory(const FlatConstants& k, const PlanarSegment& segment,
                                                double start_time_s, double dt_s) {
  return sample_trajectory(k, Chain{{segment}, start_time_s}, dt_s);
}

std::vector<TrajectorySample> sample_trajectory(const FlatConstants& k, const Chain& chain, double dt_s) {
  std::vector<TrajectorySample> samples;
  samples.reserve(static_cast<std::size_t>(sample_count(chain, dt_s)));
  visit_samples(k, chain, dt_s, [&](const TrajectorySample& s) { samples.push_back(s); });
  return samples;
}

}  // namespace flatnav
