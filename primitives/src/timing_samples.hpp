#pragma once
// What both chain timing optimizers (timing_sqp, timing_penalty) hold to the limits: the combined
// lean and the speed at kSamples points of every segment, from one fixed-size product of a
// segment's coefficients with the monomial rows of their first three derivatives there.

#include <Eigen/Core>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <span>
#include <vector>

#include "flatnav/primitives/chain.hpp"

namespace flatnav::timing {

constexpr int kSamples = 11;  // per segment, s = 0, 0.1, ..., 1

/// The monomial rows of the first three derivatives at the sample points, one block of kSamples rows
/// per derivative order.
using SampleMatrix = Eigen::Matrix<double, 3 * kSamples, kNumCoefficients, Eigen::RowMajor>;
using SampleValues = Eigen::Matrix<double, 3 * kSamples, 2>;          // per sample row, both axes
constexpr int kFirst = 0, kSecond = kSamples, kThird = 2 * kSamples;  // the row blocks
inline constexpr auto kSampleRowTable = [] {
  std::array<double, 3 * kSamples * kNumCoefficients> table{};  // row-major, as SampleMatrix
  for (int order = 1; order <= 3; ++order) {
    for (int m = 0; m < kSamples; ++m) {
      const double s = double(m) / (kSamples - 1);
      double power = 1.0;
      for (int j = order; j < kNumCoefficients; ++j, power *= s) {
        table[((order - 1) * kSamples + m) * kNumCoefficients + j] = falling_factorial(j, order) * power;
      }
    }
  }
  return table;
}();

inline Eigen::Map<const SampleMatrix> sample_rows() { return Eigen::Map<const SampleMatrix>(kSampleRowTable.data()); }

/// Row m of a block of the table.
inline const double* sample_row(int block, int m) { return kSampleRowTable.data() + (block + m) * kNumCoefficients; }

/// What a timing is optimized for. The spans must outlive the optimizer.
struct Problem {
  const FlatConstants* k = nullptr;
  std::span<const Keyframe> keyframes;
  ChainLimits target;                            ///< The limits the samples are held to.
  std::span<const double> segment_speed_limits;  ///< Per segment (infinity: none), or empty.
  double crackle_weight = 0.0;                   ///< w, seconds per unit of crackle.
  std::span<const double> lower, upper;          ///< Bounds on each log-duration.
};

/// The speed limit of segment i: the smaller of the chain's and the segment's own (one per segment,
/// infinity for none, or none given); infinity when neither applies.
inline double segment_speed_limit(const ChainLimits& limits, std::span<const double> segment_limits, std::size_t i) {
  double limit = limits.limits_speed() ? limits.speed_limit_mps : std::numeric_limits<double>::infinity();
  if (i < segment_limits.size() && std::isfinite(segment_limits[i])) limit = std::min(limit, segment_limits[i]);
  return limit;
}

/// Segment i's speed limit in the problem: the target's.
inline double speed_limit_of(const Problem& p, std::size_t i) {
  return segment_speed_limit(p.target, p.segment_speed_limits, i);
}

/// A segment's lean and speed at its samples, from its sampled derivatives.
struct SegmentSampler {
  double per_t, per_t3, per_g_t2, to_x, lean_coupling;
  SegmentSampler(const FlatConstants& k, double t)
      : per_t(1.0 / t),
        per_t3(1.0 / (t * t * t)),
        per_g_t2(1.0 / (k.gravity_mps2 * (t * t))),
        to_x(k.radius_m / k.lambda1),
        lean_coupling((k.lambda1 - k.lambda2) / k.gravity_mps2) {}
  [[nodiscard]] double lean(double d2) const { return d2 * per_g_t2; }
  [[nodiscard]] double speed(double d1, double d3) const { return to_x * (d1 * per_t + lean_coupling * d3 * per_t3); }
};

}  // namespace flatnav::timing
