#include "timing_sqp.hpp"

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <tuple>

namespace flatnav::timing {
namespace {

constexpr int kLean = 0, kSpeed = 1, kKinds = 2;
// A sample is linearized when its excess (ratio^2 - 1 against the target) is above -kNearPeak and it
// is a peak of its segment or next to one: the step then sees the samples a peak can move to.
constexpr double kNearPeak = 0.2;
// Stop once every sample is within this excess of the target and the total duration has settled.
constexpr double kSettledExcess = 0.01;
constexpr double kFirstRadius = 0.2;  // the trust region on each log-duration's step, at first
constexpr double kLargestRadius = 1.0, kSmallestRadius = 1e-3;
// The curvature of a sample's excess in its segment's log-duration: the lean goes as T^-2 (its square
// as T^-4, so 16 (1 + excess)), the speed as T^-1 (4 (1 + excess)).
constexpr double kCurvature[kKinds] = {16.0, 4.0};
// The dual's sweeps are few: the samples near a peak are nearly parallel, so the sweeps converge
// slowly, and a rough step serves (the merit decides) ...
constexpr int kDualSweeps = 5, kTrustPasses = 4;
// ... but more, up to kMostDualSweeps, while the step passes a linearized limit by more than this.
constexpr double kStepExcess = 0.005;
constexpr int kMostDualSweeps = 10;
// The first trust pass, at the unscaled B, mostly finds how far past the trust region its step goes:
// one sweep serves, and the multipliers it leaves warm the scaled passes' sweeps.
constexpr int kFirstPassSweeps = 1;
constexpr double kArmijo = 1e-4;
// A step the merit refuses down to an eighth of its length ends the optimization: the timing is then
// about where the merit stops falling, and each shorter try costs a chain solve.
constexpr int kLineSearchSteps = 4;
// The Jacobian follows each duration's effect over this many segments either side: beyond, the
// samples move by a few per cent of what they do nearby, and a wider band (8) gave the same timings
// at 7% more work.
constexpr std::size_t kJacobianBand = 5;

/// Every sample's excess, ratio^2 - 1 against the target (-1 where a segment has no speed limit),
/// indexed [(segment * kKinds + kind) * kSamples + m]; with the sum of the positive ones.
struct Samples {
  std::vector<double> excess;
  double violation = 0.0, worst = -1.0;
  [[nodiscard]] const double* of(std::size_t segment, int kind) const {
    return excess.data() + (segment * kKinds + kind) * kSamples;
  }
};

void sample_limits(const Problem& p, const Chain& chain, Samples& out) {
  const auto rows = sample_rows();
  const std::size_t n = chain.segments.size();
  const double inv_lean2 = 1.0 / (p.target.lean_limit_rad * p.target.lean_limit_rad);
  out.excess.assign(n * kKinds * kSamples, -1.0);
  out.violation = 0.0, out.worst = -1.0;
  Eigen::Matrix<double, kNumCoefficients, 2> c;
  SampleValues d;
  for (std::size_t i = 0; i < n; ++i) {
    const PlanarSegment& seg = chain.segments[i];
    const SegmentSampler at(*p.k, seg.duration_s());
    const double speed_limit = speed_limit_of(p, i);
    const double inv_speed2 = std::isfinite(speed_limit) ? 1.0 / (speed_limit * speed_limit) : 0.0;
    for (int j = 0; j < kNumCoefficients; ++j) c(j, 0) = seg.x.coefficients[j], c(j, 1) = seg.y.coefficients[j];
    d.noalias() = rows.lazyProduct(c);
    double* lean = out.excess.data() + (i * kKinds + kLean) * kSamples;
    double* speed = out.excess.data() + (i * kKinds + kSpeed) * kSamples;
    for (int m = 0; m < kSamples; ++m) {
      const double lx = at.lean(d(kSecond + m, 0)), ly = at.lean(d(kSecond + m, 1));
      lean[m] = (lx * lx + ly * ly) * inv_lean2 - 1.0;
      if (inv_speed2 > 0.0) {
        const double vx = at.speed(d(kFirst + m, 0), d(kThird + m, 0)),
                     vy = at.speed(d(kFirst + m, 1), d(kThird + m, 1));
        speed[m] = (vx * vx + vy * vy) * inv_speed2 - 1.0;
      }
    }
  }
  for (double e : out.excess) out.violation += std::max(0.0, e), out.worst = std::max(out.worst, e);
}

/// The partials of one sample's excess: in its segment's coefficients and its duration.
SegmentFunctionGradient sample_gradient(const Problem& p, const PlanarSegment& seg, std::size_t i, int kind, int m) {
  const SegmentSampler at(*p.k, seg.duration_s());
  const Coefficients* c[2] = {&seg.x.coefficients, &seg.y.coefficients};
  SegmentFunctionGradient g;
  g.segment = i;
  const double t = seg.duration_s();
  if (kind == kLean) {
    const double inv_lean2 = 1.0 / (p.target.lean_limit_rad * p.target.lean_limit_rad);
    const double* r2 = sample_row(kSecond, m);
    for (int a = 0; a < 2; ++a) {
      double d2 = 0.0;
      for (int j = 0; j < kNumCoefficients; ++j) d2 += r2[j] * (*c[a])[j];
      const double lean = at.lean(d2), d_lean = 2.0 * lean * inv_lean2;
      for (int j = 0; j < kNumCoefficients; ++j) g.d_coefficients[a][j] = d_lean * at.per_g_t2 * r2[j];
      g.d_duration_s += d_lean * (-2.0 * lean / t);
    }
    return g;
  }
  const double limit = speed_limit_of(p, i), inv_speed2 = 1.0 / (limit * limit);
  const double *r1 = sample_row(kFirst, m), *r3 = sample_row(kThird, m);
  for (int a = 0; a < 2; ++a) {
    double d1 = 0.0, d3 = 0.0;
    for (int j = 0; j < kNumCoefficients; ++j) d1 += r1[j] * (*c[a])[j], d3 += r3[j] * (*c[a])[j];
    const double v = at.speed(d1, d3), d_v = 2.0 * v * inv_speed2;
    for (int j = 0; j < kNumCoefficients; ++j)
      g.d_coefficients[a][j] = d_v * at.to_x * (at.per_t * r1[j] + at.lean_coupling * at.per_t3 * r3[j]);
    g.d_duration_s += d_v * at.to_x * at.per_t * (-d1 * at.per_t - 3.0 * at.lean_coupling * d3 * at.per_t3);
  }
  return g;
}

/// One timing and what the step needs of it.
struct Point {
  std::vector<double> x, durations, gradient;  // gradient: of the objective, in x
  ChainSolution solution;
  double objective = 0.0;
  Samples samples;
  [[nodiscard]] double merit(double weight) const { return objective + weight * samples.violation; }
};

/// Solves x's chain; false when it does not solve or the deadline passed (then `deadline_passed`).
bool evaluate(const Problem& p, const SqpOptions& o, ChainSolver& solver, Point& point, SqpResult& result) {
  if (o.deadline.passed()) {
    result.deadline_passed = true;
    return false;
  }
  ++result.evaluations;
  const std::size_t n = point.x.size();
  point.durations.resize(n);
  for (std::size_t i = 0; i < n; ++i) point.durations[i] = std::exp(point.x[i]);
  if (solver.solve(*p.k, p.keyframes, point.durations, point.solution) != SolveStatus::kOk) return false;
  point.gradient.resize(n);
  crackle_gradient(point.solution.chain, point.gradient);
  point.objective = p.crackle_weight * point.solution.cost;
  for (std::size_t i = 0; i < n; ++i) {
    point.objective += point.durations[i];
    point.gradient[i] = point.durations[i] * (1.0 + p.crackle_weight * point.gradient[i]);
  }
  sample_limits(p, point.solution.chain, point.samples);
  return true;
}

using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

/// A linearized sample, with its multiplier.
struct Row {
  std::size_t segment = 0;
  int kind = kLean, m = 0;
  double excess = 0.0, lambda = 0.0;
  Eigen::Index first = 0, count = 0;  // its Jacobian's band: the durations it depends on
};

bool is_peak(const double* e, int m) { return (m == 0 || e[m] >= e[m - 1]) && (m == kSamples - 1 || e[m] >= e[m + 1]); }

/// The samples near a peak, each with the multiplier it had in `previous` (zero if new). A segment's
/// first sample is the previous segment's last (the jets are continuous), so it is left out where
/// both segments hold it to the same limit.
void select_rows(const Problem& p, const Samples& samples, std::size_t n, const std::vector<Row>& previous,
                 std::vector<Row>& rows) {
  rows.clear();
  std::size_t from = 0;  // previous is in the same order: one pass finds the matches
  for (std::size_t i = 0; i < n; ++i) {
    for (int kind = 0; kind < kKinds; ++kind) {
      const double* e = samples.of(i, kind);
      const bool shared_start = i > 0 && (kind == kLean || speed_limit_of(p, i) == speed_limit_of(p, i - 1));
      for (int m = shared_start ? 1 : 0; m < kSamples; ++m) {
        if (e[m] <= -kNearPeak) continue;
        bool near = false;
        for (int q = std::max(0, m - 1); q <= std::min(kSamples - 1, m + 1) && !near; ++q)
          near = e[q] > -kNearPeak && is_peak(e, q);
        if (!near) continue;
        const std::size_t first = i > kJacobianBand ? i - kJacobianBand : 0;
        Row row{i, kind, m, e[m], 0.0, Eigen::Index(first), Eigen::Index(std::min(n, i + kJacobianBand + 1) - first)};
        while (from < previous.size() && std::tie(previous[from].segment, previous[from].kind, previous[from].m) <
                                             std::tie(row.segment, row.kind, row.m))
          ++from;
        if (from < previous.size() && previous[from].segment == i && previous[from].kind == kind &&
            previous[from].m == m)
          row.lambda = previous[from].lambda;
        rows.push_back(row);
      }
    }
  }
}

/// Row a of J within its band.
auto band_row(const RowMatrix& jacobian, const Row& r, std::size_t a) {
  return jacobian.row(Eigen::Index(a)).segment(r.first, r.count);
}

/// The step d = -B^-1 (g + J' lambda) of the rows' multipliers.
void step_of(const RowMatrix& jacobian, const Eigen::VectorXd& g, const Eigen::VectorXd& inv_b,
             const std::vector<Row>& rows, Eigen::VectorXd& d) {
  Eigen::VectorXd pull = g;
  for (std::size_t a = 0; a < rows.size(); ++a) {
    if (rows[a].lambda > 0.0)
      pull.segment(rows[a].first, rows[a].count) += rows[a].lambda * band_row(jacobian, rows[a], a).transpose();
  }
  d = -inv_b.cwiseProduct(pull);
}

/// The dot product of two short arrays, in four independent sums: a sweep's rows wait on each
/// other's steps, and one running sum would add its latency to every row.
double band_dot(const double* a, const double* b, Eigen::Index count) {
  double s[4] = {0.0, 0.0, 0.0, 0.0};
  Eigen::Index c = 0;
  for (; c + 4 <= count; c += 4)
    for (int q = 0; q < 4; ++q) s[q] += a[c + q] * b[c + q];
  for (; c < count; ++c) s[0] += a[c] * b[c];
  return (s[0] + s[1]) + (s[2] + s[3]);
}

/// Sweeps of projected Gauss-Seidel on the dual; returns the largest linearized excess at the step
/// during the last sweep. `scaled` holds each row's B^-1 J_a' over its band, `weight` its J_a B^-1 J_a'.
double dual_sweeps(const RowMatrix& jacobian, const RowMatrix& scaled, const std::vector<double>& weight,
                   std::vector<Row>& rows, double most_lambda, int sweeps, Eigen::VectorXd& d) {
  double worst = 0.0;
  for (int sweep = 0; sweep < sweeps; ++sweep) {
    worst = 0.0;
    for (std::size_t a = 0; a < rows.size(); ++a) {
      Row& r = rows[a];
      if (!(weight[a] > 0.0)) continue;
      const double* j = jacobian.row(Eigen::Index(a)).data() + r.first;
      const double* sj = scaled.row(Eigen::Index(a)).data() + r.first;
      double* step = d.data() + r.first;
      const double linearized = r.excess + band_dot(j, step, r.count);
      worst = std::max(worst, linearized);
      const double updated = std::clamp(r.lambda + linearized / weight[a], 0.0, most_lambda);
      if (updated == r.lambda) continue;
      const double delta = updated - r.lambda;
      for (Eigen::Index c = 0; c < r.count; ++c) step[c] -= delta * sj[c];
      r.lambda = updated;
    }
  }
  return worst;
}

/// The QP step: minimize g'd + d'Bd/2 subject to excess + J d <= 0 over the rows, B diagonal, over
/// its dual (the rows' multipliers, warm from rows[].lambda, at most most_lambda) by projected
/// Gauss-Seidel, whose residual of a row is its linearized excess at the current step: first_sweeps,
/// then one at a time up to most_sweeps while the step still passes a linearized limit (the samples
/// near one peak are nearly parallel, and the sweeps creep).
void dual_step(const RowMatrix& jacobian, const Eigen::VectorXd& g, const Eigen::VectorXd& b, std::vector<Row>& rows,
               double most_lambda, int first_sweeps, int most_sweeps, RowMatrix& scaled, std::vector<double>& weight,
               Eigen::VectorXd& d) {
  const Eigen::VectorXd inv_b = b.cwiseInverse();
  scaled.resize(jacobian.rows(), jacobian.cols());
  weight.resize(rows.size());
  for (std::size_t a = 0; a < rows.size(); ++a) {
    Row& r = rows[a];
    r.lambda = std::clamp(r.lambda, 0.0, most_lambda);
    const auto j = band_row(jacobian, r, a);
    scaled.row(Eigen::Index(a)).segment(r.first, r.count) = j.cwiseProduct(inv_b.segment(r.first, r.count).transpose());
    weight[a] = j.dot(scaled.row(Eigen::Index(a)).segment(r.first, r.count));
  }
  step_of(jacobian, g, inv_b, rows, d);
  for (int sweeps = 0; sweeps < most_sweeps;) {
    const int now = sweeps == 0 ? first_sweeps : 1;
    const double worst = dual_sweeps(jacobian, scaled, weight, rows, most_lambda, now, d);
    sweeps += now;
    if (worst <= kStepExcess) break;
  }
}

}  // namespace

SqpResult minimize_sqp(const Problem& problem, const SqpOptions& options, ChainSolver& solver, std::vector<double>& x,
                       ChainSolution& solution) {
  SqpResult result;
  const std::size_t n = x.size();
  Point point, trial;
  point.x = x;
  if (!evaluate(problem, options, solver, point, result)) return result;
  std::vector<Row> rows, previous;
  std::vector<SegmentFunctionGradient> partials;
  std::vector<double> jacobian_rows;
  RowMatrix jacobian, scaled;  // scaled: the dual's B^-1 J', row by row
  std::vector<double> weight;
  Eigen::VectorXd d(n), b(n);
  // The multipliers are capped (an elastic QP): where the step cannot meet a linearized sample
  // within the trust region, the sample's excess costs at most this, and the merit's weight stays
  // bounded. In seconds per unit of excess: the whole timing's.
  double most_lambda = 0.0;
  for (double v : point.durations) most_lambda += v;
  double radius = kFirstRadius, merit_weight = 0.0;
  while (result.evaluations < options.max_evaluations) {
    select_rows(problem, point.samples, n, previous, rows);
    partials.clear();
    for (const Row& row : rows)
      partials.push_back(
          sample_gradient(problem, point.solution.chain.segments[row.segment], row.segment, row.kind, row.m));
    jacobian_rows.resize(rows.size() * n);
    if (!rows.empty()) solver.segment_functions_jacobian(partials, jacobian_rows, kJacobianBand);
    jacobian.resize(Eigen::Index(rows.size()), Eigen::Index(n));
    for (std::size_t a = 0; a < rows.size(); ++a) {
      for (Eigen::Index j = rows[a].first; j < rows[a].first + rows[a].count; ++j)
        jacobian(Eigen::Index(a), j) = jacobian_rows[a * n + std::size_t(j)] * point.durations[std::size_t(j)];  // in x
    }
    const Eigen::Map<const Eigen::VectorXd> g(point.gradient.data(), Eigen::Index(n));
    for (std::size_t i = 0; i < n; ++i) b(i) = point.durations[i];
    for (const Row& row : rows) b(row.segment) += row.lambda * kCurvature[row.kind] * (1.0 + row.excess);
    // The trust region scales B, not the step: a scaled B keeps the step's linearized samples within
    // their limits, a scaled step would not.
    for (int pass = 0; pass < kTrustPasses; ++pass) {
      const bool first = pass == 0;
      dual_step(jacobian, g, b, rows, most_lambda, first ? kFirstPassSweeps : kDualSweeps,
                first ? kFirstPassSweeps : kMostDualSweeps, scaled, weight, d);
      const double largest = d.cwiseAbs().maxCoeff();
      if (largest <= radius * 1.01) break;
      b *= largest / radius;
    }
    for (std::size_t i = 0; i < n; ++i)
      d(i) = std::clamp(d(i), problem.lower[i] - point.x[i], problem.upper[i] - point.x[i]);
    double step = d.cwiseAbs().maxCoeff();
    if (step > radius) d *= radius / step, step = radius;
    double largest_lambda = 0.0;
    for (const Row& row : rows) largest_lambda = std::max(largest_lambda, row.lambda);
    merit_weight = std::max(merit_weight, 1.5 * largest_lambda + 1e-3);
    // Armijo on the l1 merit; its directional derivative along an SQP step is at most this.
    const double merit = point.merit(merit_weight),
                 slope = std::min(0.0, g.dot(d) - merit_weight * point.samples.violation);
    double alpha = 1.0;
    bool accepted = false;
    for (int tries = 0; tries < kLineSearchSteps && result.evaluations < options.max_evaluations;
         ++tries, alpha *= 0.5) {
      trial.x.resize(n);
      for (std::size_t i = 0; i < n; ++i) trial.x[i] = point.x[i] + alpha * d(i);
      if (!evaluate(problem, options, solver, trial, result)) {
        if (result.deadline_passed) return result;
        continue;
      }
      if (trial.merit(merit_weight) <= merit + kArmijo * alpha * slope) {
        accepted = true;
        break;
      }
    }
    if (!accepted) break;
    double before = 0.0, after = 0.0;
    for (std::size_t i = 0; i < n; ++i) before += point.durations[i], after += trial.durations[i];
    std::swap(point, trial);
    std::swap(rows, previous);
    const double moved = alpha * step;
    if (moved < options.relative_tolerance) break;
    if (point.samples.worst <= kSettledExcess && std::abs(after - before) <= options.relative_tolerance * before) break;
    if (alpha == 1.0 && step >= radius * 0.999)
      radius = std::min(kLargestRadius, 2.0 * radius);
    else if (alpha < 1.0)
      radius = std::max(kSmallestRadius, moved);
  }
  x = point.x;
  solution = std::move(point.solution);
  result.solved = true;
  return result;
}

}  // namespace flatnav::timing
