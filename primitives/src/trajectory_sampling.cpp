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
  const double duration_s = chain.duration_s();
  std::vector<TrajectorySample> samples;
  if (chain.segments.empty()) return samples;
  samples.reserve(static_cast<std::size_t>(duration_s / dt_s) + 2);
  std::size_t segment = 0;
  double segment_start_s = 0.0;  // relative to the chain start
  // Chain::value's evaluation (sample_at), walking the segments once rather than locating every
  // sample from the start. Integer steps avoid accumulating rounding in t; a last step shorter than dt/1000 merges into
  // the end.
  for (long i = 0;; ++i) {
    const double t_s = static_cast<double>(i) * dt_s;
    if (t_s >= duration_s - dt_s * 1e-3) break;
    while (segment + 1 < chain.segments.size() && t_s >= segment_start_s + chain.segments[segment].duration_s()) {
      segment_start_s += chain.segments[segment].duration_s();
      ++segment;
    }
    samples.push_back(
        sample_at(k, chain.segments[segment], t_s - segment_start_s, chain.start_time_s + segment_start_s));
  }
  const PlanarSegment& last = chain.segments.back();
  samples.push_back(sample_at(k, last, last.duration_s(), chain.start_time_s + duration_s - last.duration_s()));
  samples.back().t_s = chain.start_time_s + duration_s;
  return samples;
}

}  // namespace flatnav
