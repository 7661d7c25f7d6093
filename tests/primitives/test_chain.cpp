#include <gtest/gtest.h>

#include <limits>

#include <cmath>
#include <random>

#include "../test_support.hpp"
#include "flatnav/primitives/chain.hpp"
#include "flatnav/primitives/time_scaling.hpp"
#include "flatnav/primitives/trajectory_sampling.hpp"

namespace flatnav {
namespace {

using test::cmu;
constexpr double kDeg = M_PI / 180.0;
using Durations = std::vector<double>;

KeyframeAxis position_only(double x) { return {x, std::nullopt, std::nullopt, std::nullopt, std::nullopt}; }
KeyframeAxis at_rest(double x) { return {x, 0.0, 0.0, 0.0, 0.0}; }

/// Rest at both ends, only positions in between (free interior derivatives).
std::vector<Keyframe> waypoints(const std::vector<std::array<double, 2>>& points, double dt = 1.0) {
  std::vector<Keyframe> keyframes;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const bool end = i == 0 || i + 1 == points.size();
    keyframes.push_back({dt * i,
                         {end ? at_rest(points[i][0]) : position_only(points[i][0]),
                          end ? at_rest(points[i][1]) : position_only(points[i][1])}});
  }
  return keyframes;
}

using VecL = Eigen::Matrix<long double, Eigen::Dynamic, 1>;
using MatL = Eigen::Matrix<long double, Eigen::Dynamic, Eigen::Dynamic>;

/// The whole chain as one dense KKT system on all 10 N coefficients of one axis, in long double.
std::vector<Coefficients> dense_chain(const FlatConstants& k, const std::vector<Keyframe>& keyframes,
                                      const std::vector<double>& durations, int axis) {
  const int n = static_cast<int>(durations.size()), unknowns = 10 * n;
  std::vector<VecL> rows;
  std::vector<double> values;
  auto jet_row = [&](int segment, double s, const FlatJet& weights) {
    VecL row = VecL::Zero(unknowns);
    for (int j = 0; j < 5; ++j) {
      const Coefficients mono = monomial_derivative_row(s, j);
      for (int c = 0; c < 10; ++c) row(10 * segment + c) += weights[j] * std::pow(durations[segment], -j) * mono[c];
    }
    return row;
  };
  for (int junction = 1; junction < n; ++junction) {
    for (int j = 0; j < 5; ++j) {
      FlatJet unit{};
      unit[j] = 1.0;
      rows.push_back(jet_row(junction - 1, 1.0, unit) - jet_row(junction, 0.0, unit));
      values.push_back(0.0);
    }
  }
  for (int kf = 0; kf <= n; ++kf) {
    const KeyframeAxis& a = keyframes[kf].axes[axis];
    const std::pair<Quantity, std::optional<double>> fixed[] = {{Quantity::kPosition, a.x_m},
                                                                {Quantity::kVelocity, a.v_mps},
                                                                {Quantity::kLean, a.lean_rad},
                                                                {Quantity::kLeanRate, a.lean_rate_radps},
                                                                {Quantity::kLeanAccel, a.lean_accel_radps2}};
    for (const auto& [q, v] : fixed) {
      if (!v) continue;
      rows.push_back(kf < n ? jet_row(kf, 0.0, jet_weights(k, q)) : jet_row(n - 1, 1.0, jet_weights(k, q)));
      values.push_back(*v);
    }
  }
  const int m = static_cast<int>(rows.size());
  const auto table = crackle_hessian();
  MatL kkt = MatL::Zero(unknowns + m, unknowns + m);
  VecL rhs = VecL::Zero(unknowns + m);
  for (int s = 0; s < n; ++s)
    for (int i = 0; i < 10; ++i)
      for (int j = 0; j < 10; ++j)
        kkt(10 * s + i, 10 * s + j) = 2 * table[i][j] * std::pow(durations[s], -9) / table[9][9];
  for (int r = 0; r < m; ++r) {
    const long double scale = rows[r].cwiseAbs().maxCoeff();
    kkt.block(unknowns + r, 0, 1, unknowns) = rows[r].transpose() / scale;
    kkt.block(0, unknowns + r, unknowns, 1) = rows[r] / scale;
    rhs(unknowns + r) = values[r] / scale;
  }
  const VecL solution = kkt.fullPivLu().solve(rhs);
  std::vector<Coefficients> out(n);
  for (int s = 0; s < n; ++s)
    for (int c = 0; c < 10; ++c) out[s][c] = static_cast<double>(solution(10 * s + c));
  return out;
}

/// Relative error of the coefficient vector of every segment against the dense KKT: at most
/// `tolerance` (the dense KKT itself moves by 1e-11 when its inputs are rounded differently).
void expect_matches_dense(const FlatConstants& k, const std::vector<Keyframe>& keyframes,
                          const std::vector<double>& durations, double tolerance = 1e-10) {
  const ChainSolution sol = solve_chain(k, keyframes, durations);
  ASSERT_EQ(sol.status, SolveStatus::kOk);
  for (int axis = 0; axis < 2; ++axis) {
    const auto dense = dense_chain(k, keyframes, durations, axis);
    for (std::size_t s = 0; s < durations.size(); ++s) {
      const Segment& seg = axis == 0 ? sol.chain.segments[s].x : sol.chain.segments[s].y;
      const Eigen::VectorXd mine = test::as_vector(seg.coefficients), reference = test::as_vector(dense[s]);
      EXPECT_LE((mine - reference).norm(), tolerance * reference.norm()) << "axis " << axis << " segment " << s;
    }
  }
}

TEST(Chain, EqualsTheDenseKktOnSmallChains) {
  const FlatConstants k = cmu();
  expect_matches_dense(k, waypoints({{0, 0}, {1, 0.5}, {1.5, 2}, {3, 2}}), {1.5, 2.0, 1.2});
  // Mixed conditions: a lean and a velocity fixed in the middle, the final position free.
  std::vector<Keyframe> mixed = waypoints({{0, 0}, {1, 1}, {2, 0}});
  mixed[1].axes[0].lean_rad = 0.02;
  mixed[1].axes[1].v_mps = 0.3;
  mixed[2].axes[0].x_m.reset();
  expect_matches_dense(k, mixed, {2.0, 1.7});
  // Six keyframes: with the Hermite tables rounded from double arithmetic this missed by 1.2e-9.
  expect_matches_dense(k, waypoints({{0, 0}, {1, 0.5}, {1.5, 2}, {3, 2}, {3.5, 1}, {5, 1.5}}),
                       {0.9, 1.4, 1.1, 1.2, 1.0});
}

TEST(Chain, EqualsTheDenseKktWithMixedDurations) {
  // Durations 0.3-3 s weigh the segments' crackle up to 10^9 apart (duration^-9): the long segments,
  // whose crackle weighs least, keep 1e-9 to 8e-8 of the dense KKT (which holds 4e-12 under rounding
  // of its inputs; measured at 10 and 20 segments), held here to 2e-6. Equal durations keep 2.5e-12.
  const FlatConstants k = cmu();
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> step(-0.5, 0.5), duration(0.3, 3.0);
  for (int segments : {5, 10, 20}) {
    std::vector<std::array<double, 2>> points{{0.0, 0.0}};
    Durations durations;
    for (int i = 0; i < segments; ++i) {
      points.push_back({points.back()[0] + 0.5 + step(rng), points.back()[1] + step(rng)});
      durations.push_back(duration(rng));
    }
    expect_matches_dense(k, waypoints(points), durations, 2e-6);
  }
}

TEST(Chain, AReusedSolverGivesWhatAFreshOneGives) {
  // Its workspace grows and shrinks with the chain (the cost blocks are written in place).
  const FlatConstants k = cmu();
  ChainSolver solver;
  ChainSolution reused;
  for (int segments : {10, 3, 10, 1}) {
    std::vector<std::array<double, 2>> points{{0.0, 0.0}};
    Durations durations;
    for (int i = 0; i < segments; ++i) {
      points.push_back({points.back()[0] + 0.7, points.back()[1] + (i % 2 ? 0.3 : -0.2)});
      durations.push_back(1.0 + 0.1 * i);
    }
    const auto keyframes = waypoints(points);
    ASSERT_EQ(solver.solve(k, keyframes, durations, reused), SolveStatus::kOk) << segments;
    const ChainSolution fresh = solve_chain(k, keyframes, durations);
    ASSERT_EQ(fresh.chain.segments.size(), reused.chain.segments.size());
    for (std::size_t s = 0; s < fresh.chain.segments.size(); ++s) {
      for (int c = 0; c < kNumCoefficients; ++c) {
        EXPECT_EQ(reused.chain.segments[s].x.coefficients[c], fresh.chain.segments[s].x.coefficients[c]) << segments;
        EXPECT_EQ(reused.chain.segments[s].y.coefficients[c], fresh.chain.segments[s].y.coefficients[c]) << segments;
      }
    }
  }
}

TEST(Chain, WidelyDifferentDurationsStayOptimal) {
  // Durations 400 times apart weigh the segments' crackle 400^9 apart: a dense KKT loses its
  // constraints here, so check optimality directly: pinning any junction's full state to a
  // perturbed value (which splits the chain there) never gives a lower cost.
  const FlatConstants k = cmu();
  const auto keyframes = waypoints({{0, 0}, {0.05, 0.02}, {1, 0.5}, {8, 4}, {8.2, 4.1}});
  const std::vector<double> durations{0.05, 1.0, 20.0, 0.3};
  const ChainSolution sol = solve_chain(k, keyframes, durations);
  ASSERT_EQ(sol.status, SolveStatus::kOk);
  for (std::size_t j = 1; j + 1 < keyframes.size(); ++j) {
    EXPECT_NEAR(from_flat(k, sol.chain.segments[j].x.jet(0.0)).x_m, *keyframes[j].axes[0].x_m, 1e-9);
    const AxisState x = from_flat(k, sol.chain.segments[j].x.jet(0.0));
    const AxisState y = from_flat(k, sol.chain.segments[j].y.jet(0.0));
    for (double dv : {-1e-3, 0.0, 1e-3}) {
      auto pinned = keyframes;
      pinned[j] = keyframe_at_state(
          keyframes[j].t_s, PlanarState{{x.x_m, x.v_mps + dv, x.lean_rad, x.lean_rate_radps, x.lean_accel_radps2}, y});
      const ChainSolution other = solve_chain(k, pinned, durations);
      ASSERT_EQ(other.status, SolveStatus::kOk);
      EXPECT_GE(other.cost, sol.cost * (1 - 1e-9)) << "junction " << j << " dv " << dv;
      if (dv == 0.0) {
        EXPECT_NEAR(other.cost, sol.cost, 1e-6 * sol.cost);
      }
    }
  }
}

TEST(Chain, TwoKeyframesEqualTheSegmentQp) {
  const FlatConstants k = cmu();
  const Keyframe from{0.0, {KeyframeAxis{0.0, 0.8, 0.0, 0.0, 0.0}, KeyframeAxis{0.0, 0.0, 0.03, 0.0, 0.0}}};
  const Keyframe to{3.0, {KeyframeAxis{std::nullopt, 0.0, 0.0, 0.0, 0.0}, at_rest(1.0)}};
  const std::vector<Keyframe> keyframes{from, to};
  const ChainSolution chain = solve_chain(k, keyframes);
  const PlanarSolution segment = solve_planar(k, planar_problem(from, to), 3.0);
  ASSERT_EQ(chain.status, SolveStatus::kOk);
  ASSERT_EQ(segment.status, SolveStatus::kOk);
  for (int c = 0; c < 10; ++c) {
    EXPECT_NEAR(chain.chain.segments[0].x.coefficients[c], segment.segment.x.coefficients[c], 1e-9);
    EXPECT_NEAR(chain.chain.segments[0].y.coefficients[c], segment.segment.y.coefficients[c], 1e-9);
  }
}

double jump(const Segment& before, const Segment& after, int order) {
  return after.derivative(0.0, order) - before.derivative(before.duration_s, order);
}

TEST(Chain, JunctionsAreC4AndFreeJunctionsC8) {
  const FlatConstants k = cmu();
  std::vector<Keyframe> keyframes = waypoints({{0, 0}, {1, 0.5}, {1.5, 2}, {3, 2}, {2, 1}});
  Keyframe unconstrained;  // a junction with nothing fixed
  unconstrained.t_s = 2.5;
  keyframes.insert(keyframes.begin() + 3, unconstrained);
  const ChainSolution sol = solve_chain(k, keyframes, Durations{1, 1.5, 1, 1, 1});
  ASSERT_EQ(sol.status, SolveStatus::kOk);
  const auto& segs = sol.chain.segments;
  for (std::size_t i = 1; i < segs.size(); ++i) {
    for (const auto& [a, b] : {std::pair{&segs[i - 1].x, &segs[i].x}, std::pair{&segs[i - 1].y, &segs[i].y}}) {
      for (int order = 0; order <= 4; ++order) {  // shared jets: C4 everywhere
        EXPECT_NEAR(jump(*a, *b, order), 0.0, 1e-9 * (1.0 + std::abs(b->derivative(0.0, order))));
      }
      // Natural conditions of the free derivatives: with only x = (r/l1)(S + (l1 - l2) S''/g) fixed,
      // S^(5), S^(6) and S^(8) are continuous; with nothing fixed, everything up to S^(9).
      const bool free_junction = i == 3;
      for (int order = 5; order <= 9; ++order) {
        const bool continuous = free_junction || order == 5 || order == 6 || order == 8;
        const double scale = 1.0 + std::abs(b->derivative(0.0, order));
        if (continuous) {
          EXPECT_NEAR(jump(*a, *b, order), 0.0, 1e-6 * scale) << "junction " << i << " order " << order;
        } else {
          EXPECT_GT(std::abs(jump(*a, *b, order)), 1e-3 * scale) << "junction " << i << " order " << order;
        }
      }
    }
  }
}

TEST(Chain, KeyframeConditionsAreMet) {
  const FlatConstants k = cmu();
  std::vector<Keyframe> keyframes = waypoints({{0, 0}, {1, 0.5}, {1.5, 2}, {3, 2}});
  keyframes[2].axes[1].lean_rad = -0.01;
  keyframes[2].axes[0].v_mps = 0.2;
  const ChainSolution sol = solve_chain(k, keyframes, Durations{1.0, 2.0, 1.5});
  ASSERT_EQ(sol.status, SolveStatus::kOk);
  const auto times = sol.chain.junction_times_s();
  for (std::size_t j = 0; j < keyframes.size(); ++j) {
    const std::size_t s = std::min(j, sol.chain.segments.size() - 1);
    const double t = j < sol.chain.segments.size() ? 0.0 : sol.chain.segments[s].duration_s();
    for (int axis = 0; axis < 2; ++axis) {
      const Segment& seg = axis == 0 ? sol.chain.segments[s].x : sol.chain.segments[s].y;
      const AxisState state = from_flat(k, seg.jet(t));
      const KeyframeAxis& want = keyframes[j].axes[axis];
      if (want.x_m) {
        EXPECT_NEAR(state.x_m, *want.x_m, 1e-9);
      }
      if (want.v_mps) {
        EXPECT_NEAR(state.v_mps, *want.v_mps, 1e-9);
      }
      if (want.lean_rad) {
        EXPECT_NEAR(state.lean_rad, *want.lean_rad, 1e-12);
      }
      if (want.lean_rate_radps) {
        EXPECT_NEAR(state.lean_rate_radps, *want.lean_rate_radps, 1e-10);
      }
      if (want.lean_accel_radps2) {
        EXPECT_NEAR(state.lean_accel_radps2, *want.lean_accel_radps2, 1e-9);
      }
    }
  }
  EXPECT_NEAR(times.back(), 4.5, 1e-12);
}

TEST(Chain, ErrorPathsAreReported) {
  const FlatConstants k = cmu();
  auto keyframes = waypoints({{0, 0}, {1, 0}, {2, 0}});
  EXPECT_EQ(solve_chain(k, keyframes, Durations{1.0}).status, SolveStatus::kInvalidInput);        // wrong count
  EXPECT_EQ(solve_chain(k, keyframes, Durations{1.0, -1.0}).status, SolveStatus::kInvalidInput);  // negative
  EXPECT_EQ(solve_chain(k, keyframes, Durations{1.0, NAN}).status, SolveStatus::kInvalidInput);
  keyframes[2].t_s = 1.0;  // not strictly increasing
  EXPECT_EQ(solve_chain(k, keyframes).status, SolveStatus::kInvalidInput);
  auto nan_value = waypoints({{0, 0}, {1, 0}});
  nan_value[1].axes[0].x_m = NAN;
  EXPECT_EQ(solve_chain(k, nan_value).status, SolveStatus::kInvalidInput);
  // Only leans everywhere: position and velocity stay free (fewer than 5 independent conditions on S).
  std::vector<Keyframe> leans(3);
  for (int i = 0; i < 3; ++i) {
    leans[i].t_s = i;
    for (auto& a : leans[i].axes) a = {std::nullopt, std::nullopt, 0.0, 0.0, 0.0};
  }
  EXPECT_EQ(solve_chain(k, leans).status, SolveStatus::kUnderdetermined);
  EXPECT_EQ(solve_chain(k, std::vector<Keyframe>{keyframes[0]}, std::vector<double>{}).status,
            SolveStatus::kInvalidInput);
  // 1 m from rest to rest in 10 us or 1 us: the jets run to 1e20 and beyond, and the returned segment
  // misses its end keyframe (checked at the end of the last segment).
  const auto far = waypoints({{0, 0}, {1, 0.5}});
  for (double duration : {1e-5, 1e-6}) {
    EXPECT_EQ(solve_chain(k, far, Durations{duration}).status, SolveStatus::kIllConditioned) << duration;
  }
}

TEST(Chain, CrackleGradientMatchesFiniteDifferences) {
  const FlatConstants k = cmu();
  const auto keyframes = waypoints({{0, 0}, {1, 0.5}, {1.5, 2}, {3, 2}});
  const std::vector<double> durations{1.3, 2.1, 1.7};
  const ChainSolution sol = solve_chain(k, keyframes, durations);
  ASSERT_EQ(sol.status, SolveStatus::kOk);
  const std::vector<double> gradient = crackle_gradient(sol.chain);
  ASSERT_EQ(gradient.size(), durations.size());
  for (std::size_t i = 0; i < durations.size(); ++i) {
    const double h = 1e-5 * durations[i];
    auto plus = durations, minus = durations;
    plus[i] += h;
    minus[i] -= h;
    const double numeric = (solve_chain(k, keyframes, plus).cost - solve_chain(k, keyframes, minus).cost) / (2 * h);
    EXPECT_NEAR(gradient[i], numeric, 1e-6 * std::abs(numeric) + 1e-9) << "segment " << i;
  }
}

/// A test function of a chain: the sum over samples of squared leans and speeds (as S''/T^2 and
/// S'/T on unit time), with its partial derivatives.
double sampled_motion(const Chain& chain, ChainFunctionGradient* partial) {
  double total = 0.0;
  if (partial) {
    partial->d_coefficients.assign(chain.segments.size(), {});
    partial->d_duration_s.assign(chain.segments.size(), 0.0);
  }
  for (std::size_t i = 0; i < chain.segments.size(); ++i) {
    const PlanarSegment& seg = chain.segments[i];
    const double t = seg.duration_s();
    for (int axis = 0; axis < 2; ++axis) {
      const Coefficients& c = axis == 0 ? seg.x.coefficients : seg.y.coefficients;
      for (double s = 0.0; s <= 1.0; s += 0.125) {
        const double a = unit_derivative(c, s, 2) / (t * t), v = unit_derivative(c, s, 1) / t;
        total += a * a + v * v;
        if (!partial) continue;
        const Coefficients row2 = monomial_derivative_row(s, 2), row1 = monomial_derivative_row(s, 1);
        for (int k = 0; k < kNumCoefficients; ++k) {
          partial->d_coefficients[i][axis][k] += 2 * a * row2[k] / (t * t) + 2 * v * row1[k] / t;
        }
        partial->d_duration_s[i] += 2 * a * (-2 * a / t) + 2 * v * (-v / t);
      }
    }
  }
  return total;
}

TEST(Chain, TotalDurationDerivativeMatchesFiniteDifferences) {
  const FlatConstants k = cmu();
  // Moving ends and an axis-mixed keyframe (x's velocity fixed, y's free), so the axes factor apart.
  auto keyframes = waypoints({{0, 0}, {1, 0.5}, {1.5, 2}, {3, 2}, {4, 1}});
  keyframes.front().axes[0].v_mps = 0.3;
  keyframes[2].axes[0].v_mps = 0.4;
  keyframes.back().axes[1].v_mps = -0.2;
  const std::vector<double> durations{1.3, 2.1, 1.7, 0.9};
  ChainSolver solver;
  ChainSolution sol;
  ASSERT_EQ(solver.solve(k, keyframes, durations, sol), SolveStatus::kOk);
  ChainFunctionGradient partial;
  sampled_motion(sol.chain, &partial);
  std::vector<double> analytic(durations.size());
  solver.total_duration_derivative(partial, analytic);
  for (std::size_t i = 0; i < durations.size(); ++i) {
    const double h = 1e-5 * durations[i];
    auto plus = durations, minus = durations;
    plus[i] += h;
    minus[i] -= h;
    const double numeric = (sampled_motion(solve_chain(k, keyframes, plus).chain, nullptr) -
                            sampled_motion(solve_chain(k, keyframes, minus).chain, nullptr)) /
                           (2 * h);
    EXPECT_NEAR(analytic[i], numeric, 1e-5 * std::abs(numeric) + 1e-7) << "segment " << i;
  }
}

/// Solves the chain in `solver` and returns one row per segment: its share of sampled_motion, whose
/// whole partials go to `partial`.
std::vector<SegmentFunctionGradient> motion_rows(const FlatConstants& k, std::span<const Keyframe> keyframes,
                                                 const std::vector<double>& durations, ChainSolver& solver,
                                                 ChainFunctionGradient& partial) {
  ChainSolution sol;
  EXPECT_EQ(solver.solve(k, keyframes, durations, sol), SolveStatus::kOk);
  sampled_motion(sol.chain, &partial);
  std::vector<SegmentFunctionGradient> rows;
  for (std::size_t i = 0; i < durations.size(); ++i)
    rows.push_back({i, partial.d_coefficients[i], partial.d_duration_s[i]});
  return rows;
}

TEST(Chain, SegmentFunctionsJacobianRowsAreTheirTotalDurationDerivatives) {
  const FlatConstants k = cmu();
  // Axis-mixed keyframes, so that the axes factor apart, as in the test above.
  auto keyframes = waypoints({{0, 0}, {1, 0.5}, {1.5, 2}, {3, 2}, {4, 1}, {4.5, 2.5}});
  keyframes.front().axes[0].v_mps = 0.3;
  keyframes[2].axes[0].v_mps = 0.4;
  keyframes.back().axes[1].v_mps = -0.2;
  const std::vector<double> durations{1.3, 2.1, 1.7, 0.9, 1.1};
  ChainSolver solver;
  ChainFunctionGradient partial;
  // One row per segment's share of sampled_motion, and one more on segment 2 with other partials.
  std::vector<SegmentFunctionGradient> rows = motion_rows(k, keyframes, durations, solver, partial);
  SegmentFunctionGradient odd{2, {}, -0.7};
  for (int c = 0; c < kNumCoefficients; ++c)
    odd.d_coefficients[0][c] = 0.1 * c, odd.d_coefficients[1][c] = 0.3 - 0.05 * c;
  rows.push_back(odd);
  std::vector<double> jacobian(rows.size() * durations.size());
  solver.segment_functions_jacobian(rows, jacobian);
  for (std::size_t r = 0; r < rows.size(); ++r) {
    ChainFunctionGradient one;
    one.d_coefficients.assign(durations.size(), {});
    one.d_duration_s.assign(durations.size(), 0.0);
    one.d_coefficients[rows[r].segment] = rows[r].d_coefficients;
    one.d_duration_s[rows[r].segment] = rows[r].d_duration_s;
    std::vector<double> expected(durations.size());
    solver.total_duration_derivative(one, expected);
    for (std::size_t j = 0; j < durations.size(); ++j) {
      EXPECT_NEAR(jacobian[r * durations.size() + j], expected[j], 1e-9 * (1.0 + std::abs(expected[j])))
          << "row " << r << " duration " << j;
    }
  }
  // The segments' shares add up to the whole function's derivative.
  std::vector<double> whole(durations.size());
  solver.total_duration_derivative(partial, whole);
  for (std::size_t j = 0; j < durations.size(); ++j) {
    double sum = 0.0;
    for (std::size_t r = 0; r < durations.size(); ++r) sum += jacobian[r * durations.size() + j];
    EXPECT_NEAR(sum, whole[j], 1e-9 * (1.0 + std::abs(whole[j]))) << "duration " << j;
  }
}

TEST(Chain, ABandedJacobianKeepsItsBandAndNearsTheExactOneAsTheBandWidens) {
  const FlatConstants k = cmu();
  std::vector<std::array<double, 2>> points;
  for (int i = 0; i < 17; ++i) points.push_back({1.0 * i, 0.6 * std::sin(1.3 * i)});
  const auto keyframes = waypoints(points);
  const std::vector<double> durations(16, 1.4);
  const std::size_t n = durations.size();
  ChainSolver solver;
  ChainFunctionGradient partial;
  const std::vector<SegmentFunctionGradient> rows = motion_rows(k, keyframes, durations, solver, partial);
  std::vector<double> exact(rows.size() * n), whole(rows.size() * n);
  solver.segment_functions_jacobian(rows, exact);
  solver.segment_functions_jacobian(rows, whole, n);  // a band over the whole chain is no truncation
  double largest = 0.0;
  for (std::size_t e = 0; e < exact.size(); ++e) {
    EXPECT_NEAR(whole[e], exact[e], 1e-12 * (1.0 + std::abs(exact[e]))) << e;
    largest = std::max(largest, std::abs(exact[e]));
  }
  double previous_error = std::numeric_limits<double>::infinity();
  for (std::size_t band : {1u, 2u, 4u, 8u}) {
    std::vector<double> banded(rows.size() * n);
    solver.segment_functions_jacobian(rows, banded, band);
    double error = 0.0;
    for (std::size_t r = 0; r < rows.size(); ++r) {
      for (std::size_t j = 0; j < n; ++j) {
        if ((r > j ? r - j : j - r) > band) {
          EXPECT_EQ(banded[r * n + j], 0.0) << band << ": " << r << " " << j;
        } else {
          error = std::max(error, std::abs(banded[r * n + j] - exact[r * n + j]));
        }
      }
    }
    EXPECT_LT(error, previous_error) << "band " << band;
    previous_error = error;
  }
  EXPECT_LT(previous_error, 0.05 * largest);  // band 8
}

TEST(Chain, StretchMeetsLeanAndSpeedLimitsTightly) {
  const FlatConstants k = cmu();
  const auto keyframes = waypoints({{0, 0}, {1, 0.5}, {1.5, 2}, {3, 2}});
  const std::vector<double> durations{0.8, 0.8, 0.8};
  const ChainLimits limits{5 * kDeg, 1.0};
  const ChainStretch r = stretch_chain(k, keyframes, durations, limits);
  ASSERT_EQ(r.status, SolveStatus::kOk);
  EXPECT_GT(r.stretch_factor, 1.0);
  EXPECT_LE(max_combined_lean_rad(r.chain, k.gravity_mps2), limits.lean_limit_rad * (1 + 1e-9));
  EXPECT_LE(max_speed_mps(r.chain, k), limits.speed_limit_mps * (1 + 1e-9));
  std::vector<double> shorter = durations;
  for (double& d : shorter) d *= r.stretch_factor / 1.01;
  const ChainSolution tight = solve_chain(k, keyframes, shorter);
  EXPECT_TRUE(max_combined_lean_rad(tight.chain, k.gravity_mps2) > limits.lean_limit_rad ||
              max_speed_mps(tight.chain, k) > limits.speed_limit_mps);
}

TEST(Chain, StretchReportsAFixedLeanAboveTheLimit) {
  const FlatConstants k = cmu();
  auto keyframes = waypoints({{0, 0}, {1, 0}, {2, 0}});
  keyframes[1].axes[0].lean_rad = 6 * kDeg;
  EXPECT_EQ(stretch_chain(k, keyframes, Durations{1, 1}, {5 * kDeg, 1.0}).status, SolveStatus::kLeanLimitUnreachable);
}

TEST(Chain, HundredThousandKeyframesSolve) {
  const FlatConstants k = cmu();
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  std::vector<std::array<double, 2>> points{{0, 0}};
  for (int i = 1; i < 100000; ++i) points.push_back({points.back()[0] + 0.5 + u(rng), points.back()[1] + u(rng)});
  const auto keyframes = waypoints(points);
  const ChainSolution sol = solve_chain(k, keyframes);
  ASSERT_EQ(sol.status, SolveStatus::kOk);
  for (std::size_t j : {std::size_t{1}, std::size_t{50000}, std::size_t{99998}}) {
    EXPECT_NEAR(from_flat(k, sol.chain.segments[j].x.jet(0.0)).x_m, points[j][0], 1e-8);
    EXPECT_NEAR(from_flat(k, sol.chain.segments[j].y.jet(0.0)).x_m, points[j][1], 1e-8);
  }
  EXPECT_NEAR(from_flat(k, sol.chain.segments.back().x.jet(1.0)).v_mps, 0.0, 1e-7);
}

TEST(Chain, EvaluatesItselfOnItsOwnClockAsItsSegmentsDo) {
  const FlatConstants k = flat_constants(RobotModel{});
  const std::vector<Keyframe> keyframes = waypoints({{0, 0}, {1, 0.5}, {2.5, 0.5}, {3, 2}});
  const std::vector<double> durations{1.0, 1.5, 2.0};
  const ChainSolution solved = solve_chain(k, keyframes, durations);
  ASSERT_EQ(solved.status, SolveStatus::kOk);
  Chain chain = solved.chain;
  chain.start_time_s = 10.0;
  EXPECT_DOUBLE_EQ(chain.end_time_s(), 14.5);
  // Inside each segment: the segment's own state and torque at the local time.
  double segment_start_s = chain.start_time_s;
  for (const PlanarSegment& s : chain.segments) {
    for (double u : {0.0, 0.3, 0.9}) {
      const double t_s = segment_start_s + u * s.duration_s();
      const TrajectorySample value = chain.value(k, t_s);
      const TrajectorySample expected = sample_at(k, s, u * s.duration_s(), segment_start_s);
      EXPECT_NEAR(value.t_s, t_s, 1e-12);
      EXPECT_NEAR(value.x.x_m, expected.x.x_m, 1e-12);
      EXPECT_NEAR(value.y.v_mps, expected.y.v_mps, 1e-12);
      EXPECT_NEAR(value.x.lean_rad, expected.x.lean_rad, 1e-12);
      EXPECT_NEAR(value.torque_y_nm, expected.torque_y_nm, 1e-9);
      const PlanarState state = chain.state(k, t_s);
      EXPECT_EQ(state.x.x_m, value.x.x_m);
      EXPECT_EQ(state.y.lean_rate_radps, value.y.lean_rate_radps);
    }
    segment_start_s += s.duration_s();
  }
  // Before its start the start state, after its end the end state (the time clamped).
  const TrajectorySample before = chain.value(k, 0.0), after = chain.value(k, 100.0);
  EXPECT_DOUBLE_EQ(before.t_s, 10.0);
  EXPECT_NEAR(before.x.x_m, 0.0, 1e-9);
  EXPECT_DOUBLE_EQ(after.t_s, 14.5);
  EXPECT_NEAR(after.x.x_m, 3.0, 1e-9);
  EXPECT_NEAR(after.y.x_m, 2.0, 1e-9);
  EXPECT_NEAR(after.x.v_mps, 0.0, 1e-9);
}

}  // namespace
}  // namespace flatnav
