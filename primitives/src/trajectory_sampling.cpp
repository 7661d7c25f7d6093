#include "flatnav/primitives/trajectory_sampling.hpp"

namespace flatnav {

TrajectorySample sample_at(const FlatConstants& k, const PlanarSegment& segment, double t_s, double start_time_s) {
  const FlatJet jx = segment.x.jet(t_s);
  const FlatJet jy = segment.y.jet(t_s);
  return {start_time_s + t_s,          from_flat(k, jx),          from_flat(k, jy),
          ball_angle_rad(k, jx),       ball_angle_rad(k, jy),     torque_nonlinear_nm(k, jx),
          torque_nonlinear_nm(k, jy)};
}

std::vector<TrajectorySample> sample_trajectory(const FlatConstants& k, const PlanarSegment& segment,
                                                double start_time_s, double dt_s) {
  const double duration_s = segment.duration_s();
  std::vector<TrajectorySample> samples;
  samples.reserve(static_cast<std::size_t>(duration_s / dt_s) + 2);
  // Integer steps avoid accumulating rounding in t.
  for (long i = 0;; ++i) {
    const double t_s = static_cast<double>(i) * dt_s;
    if (t_s >= duration_s - dt_s * 1e-3) break;
    samples.push_back(sample_at(k, segment, t_s, start_time_s));
  }
  samples.push_back(sample_at(k, segment, duration_s, start_time_s));
  return samples;
}

}  // namespace flatnav
