// The chain as a trajectory: its clock and its evaluation, the one place a chain is read at a time.
#include <algorithm>

#include "flatnav/primitives/chain.hpp"

namespace flatnav {
namespace {

/// The segment that holds t_s (on the chain's clock, clamped to the chain) and the time into it.
std::pair<const PlanarSegment*, double> locate(const Chain& chain, double t_s) {
  double local = std::max(0.0, t_s - chain.start_time_s);
  for (const PlanarSegment& s : chain.segments) {
    if (local <= s.duration_s()) return {&s, local};
    local -= s.duration_s();
  }
  const PlanarSegment& last = chain.segments.back();
  return {&last, last.duration_s()};
}

}  // namespace

double Chain::duration_s() const {
  double total = 0.0;
  for (const PlanarSegment& s : segments) total += s.duration_s();
  return total;
}

std::vector<double> Chain::junction_times_s() const {
  std::vector<double> times{start_time_s};
  for (const PlanarSegment& s : segments) times.push_back(times.back() + s.duration_s());
  return times;
}

TrajectorySample Chain::value(const FlatConstants& k, double t_s) const {
  const auto [segment, local] = locate(*this, t_s);
  const auto [jx, jy] = planar_jets(*segment, local);
  return {std::clamp(t_s, start_time_s, end_time_s()),
          from_flat(k, jx),
          from_flat(k, jy),
          ball_angle_rad(k, jx),
          ball_angle_rad(k, jy),
          torque_nonlinear_nm(k, jx),
          torque_nonlinear_nm(k, jy)};
}

PlanarState Chain::state(const FlatConstants& k, double t_s) const {
  const auto [segment, local] = locate(*this, t_s);
  const auto [jx, jy] = planar_jets(*segment, local);
  return {from_flat(k, jx), from_flat(k, jy)};
}

}  // namespace flatnav
