// The chain as a trajectory: its clock and its evaluation, the one place a chain is read at a time.
#include <algorithm>

#include "flatnav/primitives/chain.hpp"
#include "flatnav/primitives/trajectory_sampling.hpp"

namespace flatnav {
namespace {

/// The segment that holds t_s (on the chain's clock, clamped to the chain), the time into it, and
/// its start on the chain's clock.
struct Located {
  const PlanarSegment* segment;
  double local_s;
  double segment_start_s;
};

Located locate(const Chain& chain, double t_s) {
  double local = std::max(0.0, t_s - chain.start_time_s), start = chain.start_time_s;
  for (const PlanarSegment& s : chain.segments) {
    if (local <= s.duration_s()) return {&s, local, start};
    local -= s.duration_s();
    start += s.duration_s();
  }
  const PlanarSegment& last = chain.segments.back();
  return {&last, last.duration_s(), start - last.duration_s()};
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
  const Located at = locate(*this, t_s);
  return sample_at(k, *at.segment, at.local_s, at.segment_start_s);
}

PlanarState Chain::state(const FlatConstants& k, double t_s) const {
  const Located at = locate(*this, t_s);
  return segment_state(k, *at.segment, at.local_s);
}

}  // namespace flatnav
