#include "timing_penalty.hpp"

#include <nlopt.h>

#include <Eigen/Core>

#include <algorithm>
#include <cmath>

namespace flatnav::timing {
namespace {

double limit_penalty(const Problem& p, const Chain& chain, ChainFunctionGradient& partial) {
  const ChainLimits& target = p.target;
  const auto rows = sample_rows();
  const double inv_lean2 = 1.0 / (target.lean_limit_rad * target.lean_limit_rad);
  const std::size_t n = chain.segments.size();
  partial.d_coefficients.assign(n, {});
  partial.d_duration_s.assign(n, 0.0);
  double penalty = 0.0;
  Eigen::Matrix<double, kNumCoefficients, 2> c;
  SampleValues d, weights;
  for (std::size_t i = 0; i < n; ++i) {
    const double speed_limit = speed_limit_of(p, i);
    const bool speed = std::isfinite(speed_limit);
    const double inv_speed2 = speed ? 1.0 / (speed_limit * speed_limit) : 0.0;
    const PlanarSegment& seg = chain.segments[i];
    const SegmentSampler at(*p.k, seg.duration_s());
    for (int j = 0; j < kNumCoefficients; ++j) c(j, 0) = seg.x.coefficients[j], c(j, 1) = seg.y.coefficients[j];
    d.noalias() = rows.lazyProduct(c);
    bool active = false;
    for (int m = 0; m < kSamples; ++m) {
      double lean[2], v[2];
      for (int a = 0; a < 2; ++a) {
        lean[a] = at.lean(d(kSecond + m, a));
        v[a] = at.speed(d(kFirst + m, a), d(kThird + m, a));
      }
      const double lean_excess = (lean[0] * lean[0] + lean[1] * lean[1]) * inv_lean2 - 1.0;
      const double speed_excess = speed ? (v[0] * v[0] + v[1] * v[1]) * inv_speed2 - 1.0 : 0.0;
      if (lean_excess <= 0.0 && speed_excess <= 0.0) continue;
      if (!active) weights.setZero(), active = true;
      if (lean_excess > 0.0) {
        penalty += lean_excess * lean_excess;
        for (int a = 0; a < 2; ++a) {
          const double d_lean = 2.0 * lean_excess * 2.0 * lean[a] * inv_lean2;  // dP / d lean_a
          weights(kSecond + m, a) += d_lean * at.per_g_t2;
          partial.d_duration_s[i] += d_lean * (-2.0 * lean[a] * at.per_t);
        }
      }
      if (speed_excess > 0.0) {
        penalty += speed_excess * speed_excess;
        for (int a = 0; a < 2; ++a) {
          const double d_v = 2.0 * speed_excess * 2.0 * v[a] * inv_speed2;
          weights(kFirst + m, a) += d_v * at.to_x * at.per_t;
          weights(kThird + m, a) += d_v * at.to_x * at.lean_coupling * at.per_t3;
          partial.d_duration_s[i] +=
              d_v * at.to_x * at.per_t *
              (-d(kFirst + m, a) * at.per_t - 3.0 * at.lean_coupling * d(kThird + m, a) * at.per_t3);
        }
      }
    }
    if (!active) continue;
    const Eigen::Matrix<double, kNumCoefficients, 2> d_c = rows.transpose().lazyProduct(weights);
    for (int a = 0; a < 2; ++a)
      for (int j = 0; j < kNumCoefficients; ++j) partial.d_coefficients[i][a][j] = d_c(j, a);
  }
  return penalty;
}

/// What the optimizer minimizes, over log-durations (which keeps them positive).
struct Objective {
  const Problem* problem;
  ChainSolver* solver;
  double mu = 0.0;
  ChainSolution solution;
  ChainFunctionGradient partial;
  std::vector<double> durations, penalty_gradient, crackle;
  int evaluations = 0;
  Deadline deadline;
  nlopt_opt optimizer = nullptr;  // stopped from here when the deadline passes

  double operator()(unsigned n, const double* log_durations, double* gradient) {
    ++evaluations;
    if (deadline.passed()) {
      nlopt_force_stop(optimizer);
      return HUGE_VAL;
    }
    durations.resize(n);
    for (unsigned i = 0; i < n; ++i) durations[i] = std::exp(log_durations[i]);
    if (solver->solve(*problem->k, problem->keyframes, durations, solution) != SolveStatus::kOk) return HUGE_VAL;
    const double penalty = limit_penalty(*problem, solution.chain, partial);
    const double weight = problem->crackle_weight;
    if (gradient != nullptr) {
      crackle.resize(n);
      crackle_gradient(solution.chain, crackle);
      penalty_gradient.resize(n);
      solver->total_duration_derivative(partial, penalty_gradient);
      for (unsigned i = 0; i < n; ++i) {
        gradient[i] = durations[i] * (1.0 + weight * crackle[i] + mu * penalty_gradient[i]);
      }
    }
    double total = 0.0;
    for (double d : durations) total += d;
    return total + weight * solution.cost + mu * penalty;
  }
};

double objective_callback(unsigned n, const double* x, double* gradient, void* data) {
  return (*static_cast<Objective*>(data))(n, x, gradient);
}

}  // namespace

struct PenaltyTiming::State {
  Objective objective;
  std::unique_ptr<nlopt_opt_s, decltype(&nlopt_destroy)> optimizer{nullptr, &nlopt_destroy};
};

PenaltyTiming::PenaltyTiming(const Problem& problem, double relative_tolerance, Deadline deadline, ChainSolver& solver)
    : state_(std::make_unique<State>()) {
  const unsigned n = static_cast<unsigned>(problem.lower.size());
  state_->objective.problem = &problem;
  state_->objective.solver = &solver;
  state_->objective.deadline = deadline;
  state_->optimizer.reset(nlopt_create(NLOPT_LD_LBFGS, n));
  nlopt_opt opt = state_->optimizer.get();
  state_->objective.optimizer = opt;
  nlopt_set_min_objective(opt, objective_callback, &state_->objective);
  nlopt_set_lower_bounds(opt, problem.lower.data());
  nlopt_set_upper_bounds(opt, problem.upper.data());
  // The variables are log-durations: an absolute step of x there is a share x of a duration.
  nlopt_set_xtol_abs1(opt, relative_tolerance);
  nlopt_set_ftol_rel(opt, 1e-8);
}

PenaltyTiming::~PenaltyTiming() = default;

void PenaltyTiming::round(double mu, int max_evaluations, std::vector<double>& x) {
  state_->objective.mu = mu;
  nlopt_set_maxeval(state_->optimizer.get(), std::max(1, max_evaluations));
  std::vector<double> trial = x;
  double minimum = 0.0;
  const nlopt_result code = nlopt_optimize(state_->optimizer.get(), trial.data(), &minimum);
  // Any failure of the optimizer keeps the last good timing.
  if (code > 0 || code == NLOPT_ROUNDOFF_LIMITED || code == NLOPT_MAXEVAL_REACHED) x = trial;
}

int PenaltyTiming::evaluations() const { return state_->objective.evaluations; }

}  // namespace flatnav::timing
