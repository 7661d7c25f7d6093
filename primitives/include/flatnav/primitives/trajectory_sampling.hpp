#pragma once
// Sampling a segment or a chain into physical states at a fixed step, the form the CSV writer, the
// simulator and the plots consume (each sample of a chain is Chain::value).

#include <algorithm>
#include <utility>
#include <vector>

#include "flatnav/primitives/chain.hpp"
#include "flatnav/primitives/segment.hpp"

namespace flatnav {

/// The full state of both axes at t_s seconds from the segment start (lighter than sample_at: no
/// ball angle, no torque).
[[nodiscard]] PlanarState segment_state(const FlatConstants& k, const PlanarSegment& segment, double t_s);

/// The state at time t_s seconds from the segment start; start_time_s is added to `t_s` of the result.
[[nodiscard]] TrajectorySample sample_at(const FlatConstants& k, const PlanarSegment& segment, double t_s,
                                         double start_time_s = 0.0);

/// One sample every dt_s from the start to the end, the last exactly at the end
/// (a final step shorter than dt_s/1000 is merged into the end sample).
/// Preconditions: dt_s > 0, finite.
[[nodiscard]] std::vector<TrajectorySample> sample_trajectory(const FlatConstants& k, const PlanarSegment& segment,
                                                              double start_time_s, double dt_s);

/// The same over a whole chain, from chain.start_time_s to its end.
[[nodiscard]] std::vector<TrajectorySample> sample_trajectory(const FlatConstants& k, const Chain& chain, double dt_s);

/// How many samples sample_trajectory(k, chain, dt_s) has: one every dt_s from the start, and the end's
/// (0 for a chain without segments).
[[nodiscard]] long sample_count(const Chain& chain, double dt_s);

/// Calls visit(sample) on samples [first, last) of those sample_trajectory(k, chain, dt_s) returns, in
/// order, without keeping them: a long plan's samples are megabytes, and parts of them can be made on
/// several threads. Indices past sample_count are ignored.
template <typename Visit>
void visit_samples(const FlatConstants& k, const Chain& chain, double dt_s, long first, long last, Visit&& visit) {
  const long count = sample_count(chain, dt_s);
  last = std::min(last, count);
  if (first >= last) return;
  const double duration_s = chain.duration_s();
  std::size_t segment = 0;
  double segment_start_s = 0.0;  // relative to the chain start
  // Chain::value's evaluation (sample_at), walking the segments once rather than locating every
  // sample from the start. Integer steps avoid accumulating rounding in t; the last sample is the end.
  for (long i = first; i < std::min(last, count - 1); ++i) {
    const double t_s = static_cast<double>(i) * dt_s;
    while (segment + 1 < chain.segments.size() && t_s >= segment_start_s + chain.segments[segment].duration_s()) {
      segment_start_s += chain.segments[segment].duration_s();
      ++segment;
    }
    visit(sample_at(k, chain.segments[segment], t_s - segment_start_s, chain.start_time_s + segment_start_s));
  }
  if (last < count) return;
  const PlanarSegment& end_segment = chain.segments.back();
  TrajectorySample end =
      sample_at(k, end_segment, end_segment.duration_s(), chain.start_time_s + duration_s - end_segment.duration_s());
  end.t_s = chain.start_time_s + duration_s;
  visit(end);
}

/// All of them: visit_samples(k, chain, dt_s, 0, sample_count(chain, dt_s), visit).
template <typename Visit>
void visit_samples(const FlatConstants& k, const Chain& chain, double dt_s, Visit&& visit) {
  visit_samples(k, chain, dt_s, 0, sample_count(chain, dt_s), std::forward<Visit>(visit));
}

}  // namespace flatnav
