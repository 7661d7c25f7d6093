#pragma once
// Sampling a segment or a chain into physical states at a fixed step, the form the CSV writer, the
// simulator and the plots consume (each sample of a chain is Chain::value).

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

}  // namespace flatnav
