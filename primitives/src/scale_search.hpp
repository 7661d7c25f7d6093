#pragma once
// The shortest time scale that meets a limit: the search behind every lean-
// and speed-limit stretch (one segment or a whole chain). The caller supplies
// a trial that re-solves at a scale and reports its worst measure over limit.

#include <algorithm>
#include <cmath>

#include "flatnav/primitives/status.hpp"

namespace flatnav {

struct ScaleTrial {
  SolveStatus status = SolveStatus::kOk;
  double ratio = 0.0;  ///< Worst measure / limit: feasible when <= 1.
};

struct ScaleSearch {
  SolveStatus status = SolveStatus::kOk;
  double scale = 1.0;  ///< Shortest feasible scale found (within `bracket_ratio` of the true one).
};

/// Finds the smallest scale >= 1 whose trial is feasible, given that scale 1
/// gave `ratio_at_one` > 1. Measures fall roughly as scale^-2 (leans) or
/// scale^-1 (speeds): the search tries that guess, then doubles; when nothing
/// up to max_scale is feasible it scans from 1 to the guess by factors of 1.25
/// (for windows a non-monotone measure leaves); then it shrinks the bracket by
/// secant steps on log(ratio) against log(scale).
/// kLeanLimitUnreachable when no scale up to `max_scale` is feasible.
template <typename Trial>
ScaleSearch find_shortest_scale(Trial&& trial, double ratio_at_one, double bracket_ratio = 1.005,
                                double max_scale = 1e4) {
  constexpr double kProbeAbove = 1.001;  // just above an estimate lands on the feasible side when it is good
  constexpr double kScanStep = 1.25;
  double lo = 1.0, lo_ratio = ratio_at_one;
  double hi = std::max(1.01, std::sqrt(ratio_at_one));
  ScaleTrial at_hi = trial(hi);
  if (at_hi.status != SolveStatus::kOk) return {at_hi.status, hi};
  const double guess = hi;
  while (at_hi.ratio > 1.0 && hi * 2.0 <= max_scale) {  // monotone: the answer lies above
    lo = hi, lo_ratio = at_hi.ratio;
    hi *= 2.0;
    at_hi = trial(hi);
    if (at_hi.status != SolveStatus::kOk) return {at_hi.status, hi};
  }
  if (at_hi.ratio > 1.0) {
    // Not monotone after all (fixed boundary leans and lean accelerations can make longer worse):
    // scan up to the guess in small steps, so a window of feasible scales below it is not missed.
    lo = 1.0, lo_ratio = ratio_at_one;
    for (hi = kScanStep;; hi *= kScanStep) {
      if (hi >= guess) return {SolveStatus::kLeanLimitUnreachable, hi};
      at_hi = trial(hi);
      if (at_hi.status != SolveStatus::kOk) return {at_hi.status, hi};
      if (at_hi.ratio <= 1.0) break;
      lo = hi, lo_ratio = at_hi.ratio;
    }
  }
  double hi_ratio = at_hi.ratio;
  while (hi / lo > bracket_ratio) {
    // Where the line through (log scale, log ratio) of both ends meets ratio 1.
    const double f0 = std::log(lo_ratio), f1 = std::log(std::max(hi_ratio, 1e-300));
    double estimate = f0 > f1 ? std::exp(std::log(lo) + std::log(hi / lo) * f0 / (f0 - f1)) : std::sqrt(lo * hi);
    double probe = std::clamp(estimate * kProbeAbove, lo * kProbeAbove, hi / kProbeAbove);
    if (probe <= lo || probe >= hi) probe = std::sqrt(lo * hi);
    for (int side = 0; side < 2 && hi / lo > bracket_ratio; ++side) {
      const ScaleTrial t = trial(probe);
      if (t.status != SolveStatus::kOk) return {t.status, probe};
      if (t.ratio <= 1.0) {
        hi = probe, hi_ratio = t.ratio;
        probe = std::max(lo * kProbeAbove, probe / bracket_ratio * kProbeAbove);  // then just below
      } else {
        lo = probe, lo_ratio = t.ratio;
        break;
      }
    }
  }
  return {SolveStatus::kOk, hi};
}

}  // namespace flatnav
