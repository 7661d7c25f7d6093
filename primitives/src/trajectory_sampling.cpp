#include "flatnav/primitives/trajectory_sampling.hpp"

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

std::vector<TrajectorySample> sample_trajectory(const FlatConstants& k, const PlanarSegment& segment,
                                                double start_time_s, double dt_s) {
  return sample_trajectory(k, Chain{{segment}, start_time_s}, dt_s);
}

std::vector<TrajectorySample> sample_trajectory(const FlatConstants& k, const Chain& chain, double dt_s) {
  std::vector<TrajectorySample> samples;
  if (!chain.segments.empty()) samples.reserve(static_cast<std::size_t>(chain.duration_s() / dt_s) + 2);
  visit_samples(k, chain, dt_s, [&](const TrajectorySample& s) { samples.push_back(s); });
  return samples;
}

}  // namespace flatnav
