#include "flatnav/planner/ompl_planner.hpp"

#include <chrono>
#include <cmath>
#include <limits>

#include <ompl/base/PlannerData.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/ScopedState.h>
#include <ompl/base/goals/GoalSampleableRegion.h>
#include <ompl/base/goals/GoalState.h>
#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/base/spaces/SE2StateSpace.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/PathSimplifier.h>
#include <ompl/geometric/planners/informedtrees/BITstar.h>
#include <ompl/geometric/planners/prm/PRMstar.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/util/Console.h>

#include "flatnav/maps/collision.hpp"
#include "flatnav/planner/trajectory_builder.hpp"
#include "flatnav/primitives/lattice.hpp"
#include "flatnav/primitives/trajectory_sampling.hpp"

namespace flatnav {
namespace ob = ompl::base;
namespace og = ompl::geometric;
namespace {

using Clock = std::chrono::steady_clock;
constexpr double kMinStep_m = 1e-4;  // a motion whose clearance margin falls below this counts as contact

ob::PlannerPtr make_planner(OmplKeyframeSource source, const ob::SpaceInformationPtr& si) {
  switch (source) {
    case OmplKeyframeSource::kRrtConnect: return std::make_shared<og::RRTConnect>(si);
    case OmplKeyframeSource::kBitStar: {
      auto bit = std::make_shared<og::BITstar>(si);
      // One pruning pass over a large graph is a single step of BIT*'s loop, between two looks at the
      // termination condition: with pruning, a solve can overrun its budget several times over.
      bit->setPruning(false);
      return bit;
    }
    case OmplKeyframeSource::kPrmStar: return std::make_shared<og::PRMstar>(si);
  }
  return nullptr;
}

std::array<double, 2> xy_of(const ob::StateSpacePtr& space, const ob::State* state) {
  if (space->getType() == ob::STATE_SPACE_SE2) {
    const auto* s = state->as<ob::SE2StateSpace::StateType>();
    return {s->getX(), s->getY()};
  }
  const auto* s = state->as<ob::RealVectorStateSpace::StateType>();
  return {s->values[0], s->values[1]};
}

void set_xy(const ob::StateSpacePtr& space, ob::State* state, const std::array<double, 2>& p) {
  if (space->getType() == ob::STATE_SPACE_SE2) {
    state->as<ob::SE2StateSpace::StateType>()->setXY(p[0], p[1]);
    state->as<ob::SE2StateSpace::StateType>()->setYaw(0.0);
    return;
  }
  state->as<ob::RealVectorStateSpace::StateType>()->values[0] = p[0];
  state->as<ob::RealVectorStateSpace::StateType>()->values[1] = p[1];
}

}  // namespace

std::optional<OmplKeyframeSource> parse_ompl_source(const std::string& name) {
  if (name == "rrtconnect") return OmplKeyframeSource::kRrtConnect;
  if (name == "bitstar") return OmplKeyframeSource::kBitStar;
  if (name == "prmstar") return OmplKeyframeSource::kPrmStar;
  return std::nullopt;
}

ClearanceMotionValidator::ClearanceMotionValidator(const ob::SpaceInformationPtr& si, const PlanningMap& map,
                                                   double margin_m)
    : ob::MotionValidator(si), map_(map), radius_m_(map.footprint_radius_m() + margin_m) {}

double ClearanceMotionValidator::free_fraction(const double* a, const double* b) const {
  const double length = std::hypot(b[0] - a[0], b[1] - a[1]);
  const double radius = radius_m_;
  for (double s = 0.0;;) {
    const double t = length > 0.0 ? s / length : 1.0;
    const double margin =
        map_.field().clearance_lower_bound_m(a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])) - radius;
    if (margin < kMinStep_m) return t;
    if (s >= length) return 1.0;
    s = std::min(length, s + margin);
  }
}

bool ClearanceMotionValidator::checkMotion(const ob::State* s1, const ob::State* s2) const {
  const auto a = xy_of(si_->getStateSpace(), s1), b = xy_of(si_->getStateSpace(), s2);
  const bool ok = free_fraction(a.data(), b.data()) >= 1.0;
  ok ? ++valid_ : ++invalid_;
  return ok;
}

bool ClearanceMotionValidator::checkMotion(const ob::State* s1, const ob::State* s2,
                                           std::pair<ob::State*, double>& last_valid) const {
  const auto a = xy_of(si_->getStateSpace(), s1), b = xy_of(si_->getStateSpace(), s2);
  const double t = free_fraction(a.data(), b.data());
  if (t >= 1.0) return ++valid_, true;
  // Back off a little from the contact so the last valid state is valid itself.
  last_valid.second = std::max(0.0, t - 1e-3);
  if (last_valid.first) si_->getStateSpace()->interpolate(s1, s2, last_valid.second, last_valid.first);
  ++invalid_;
  return false;
}

ob::SpaceInformationPtr make_plane_space(const PlanningMap& map, double margin_m) {
  const ClearanceField& f = map.field();
  auto space = std::make_shared<ob::RealVectorStateSpace>(2);
  ob::RealVectorBounds bounds(2);
  bounds.setLow(0, f.origin_x_m());
  bounds.setHigh(0, f.origin_x_m() + f.width() * f.resolution_m());
  bounds.setLow(1, f.origin_y_m());
  bounds.setHigh(1, f.origin_y_m() + f.height() * f.resolution_m());
  space->setBounds(bounds);
  auto si = std::make_shared<ob::SpaceInformation>(space);
  const double radius = map.footprint_radius_m() + margin_m;
  si->setStateValidityChecker([&map, radius](const ob::State* s) {
    const auto* v = s->as<ob::RealVectorStateSpace::StateType>();
    return map.field().footprint_free(v->values[0], v->values[1], radius);
  });
  si->setMotionValidator(std::make_shared<ClearanceMotionValidator>(si, map, margin_m));
  si->setup();
  return si;
}

namespace {

PlanResult ompl_attempt(const FlatConstants& k, const PlanningMap& map, const ChainLimits& limits,
                        const PlanarState& start_state, const PlanGoal& goal, const OmplPlanOptions& options,
                        double margin_m, double solve_budget_ms, Clock::time_point deadline) {
  const auto begin = Clock::now();
  PlanResult result;
  result.source = KeyframeSource::kOmpl;
  result.limits = limits;
  const auto finish = [&](PlanStatus status) {
    result.status = status;
    result.planning_time_ms = std::chrono::duration<double, std::milli>(Clock::now() - begin).count();
    return result;
  };
  const ob::SpaceInformationPtr si = make_plane_space(map, margin_m);
  auto pdef = std::make_shared<ob::ProblemDefinition>(si);
  ob::ScopedState<ob::RealVectorStateSpace> start(si->getStateSpace()), target(si->getStateSpace());
  start[0] = start_state.x.x_m, start[1] = start_state.y.x_m;
  target[0] = goal.position_m[0], target[1] = goal.position_m[1];
  pdef->setStartAndGoalStates(start, target, 1e-6);
  pdef->setOptimizationObjective(std::make_shared<ob::PathLengthOptimizationObjective>(si));
  const ob::PlannerPtr planner = make_planner(options.source, si);
  planner->setProblemDefinition(pdef);
  planner->setup();
  const ob::PlannerStatus status = planner->solve(solve_budget_ms / 1000.0);
  if (options.record_reach) {
    ob::PlannerData data(si);
    planner->getPlannerData(data);
    for (unsigned i = 0; i < data.numVertices(); ++i) {
      const auto p = xy_of(si->getStateSpace(), data.getVertex(i).getState());
      result.reach_m.push_back({float(p[0]), float(p[1])});
    }
  }
  result.expansions = static_cast<long>(si->getMotionValidator()->getValidMotionCount() +
                                        si->getMotionValidator()->getInvalidMotionCount());
  if (status != ob::PlannerStatus::EXACT_SOLUTION) return finish(PlanStatus::kBudgetExhausted);

  auto& path = *pdef->getSolutionPath()->as<og::PathGeometric>();
  og::PathSimplifier simplifier(si);
  simplifier.reduceVertices(path);
  simplifier.shortcutPath(path);
  std::vector<std::array<double, 2>> vertices;
  for (std::size_t i = 0; i < path.getStateCount(); ++i)
    vertices.push_back(xy_of(si->getStateSpace(), path.getState(i)));
  vertices.front() = {start_state.x.x_m, start_state.y.x_m};
  vertices.back() = goal.position_m;
  result.keyframes_m = vertices;
  result.solutions = 1;

  TrajectoryBuildRequest request;
  request.start = start_state;
  request.goal_m = goal.position_m, request.goal_velocity_mps = goal.velocity_mps;
  request.limits = limits;
  request.fallback = rest_to_rest_chain(k, limits, start_state, vertices, goal.velocity_mps);
  request.smooth = options.smooth;
  request.keyframe_spacing_m = options.keyframe_spacing_m;
  request.deadline = Deadline(deadline);
  for (std::size_t i = 1; i + 1 < vertices.size(); ++i) request.waypoints.push_back({vertices[i], {0.0, 0.0}});
  const TrajectoryBuild built = build_trajectory(k, map, request);
  if (built.status != PlanStatus::kOk) return finish(built.status);
  result.chain = built.chain;
  result.min_clearance_m = built.min_clearance_m;
  result.smoothed = built.smoothed;
  return finish(PlanStatus::kOk);
}

}  // namespace

PlanResult plan_with_ompl(const FlatConstants& k, const PlanningMap& map, const PlanningProblem& problem,
                          const OmplPlanOptions& options) {
  PlanResult result;
  result.source = KeyframeSource::kOmpl;
  if (!problem.validate().valid() || !problem.limits) {
    result.status = PlanStatus::kInvalidProblem;
    return result;
  }
  const ChainLimits& limits = problem.limits->normal;
  const PlanarState& start_state = problem.start;
  const PlanGoal& goal = problem.goal;
  result.limits = limits;
  const ClearanceField& field = map.field();
  const double radius = map.footprint_radius_m();
  const int component = map.component(goal.position_m[0], goal.position_m[1]);
  if (!field.footprint_free(start_state.x.x_m, start_state.y.x_m, radius)) {
    result.status = PlanStatus::kStartInCollision;
    return result;
  }
  if (!field.footprint_free(goal.position_m[0], goal.position_m[1], radius)) {
    result.status = PlanStatus::kGoalInCollision;
    return result;
  }
  if (component == 0 || map.component(start_state.x.x_m, start_state.y.x_m) != component) {
    result.status = PlanStatus::kGoalUnreachable;
    return result;
  }
  // Both attempts share one budget: OMPL's searches get kSolveShare of it (BIT* and PRM* use all the
  // time they are given), the chain built from the polyline the rest.
  constexpr double kSolveShare = 0.8;
  const auto begin = Clock::now();
  const double budget = problem.termination.time_budget_ms;
  const double margin = options.search_margin_m;
  // No smoothing round starts after this, so that the whole call keeps its budget.
  const auto deadline = begin + std::chrono::microseconds(static_cast<long long>(900.0 * budget));
  if (margin > 0.0 && field.footprint_free(start_state.x.x_m, start_state.y.x_m, radius + margin) &&
      field.footprint_free(goal.position_m[0], goal.position_m[1], radius + margin)) {
    result = ompl_attempt(k, map, limits, start_state, goal, options, margin, 0.5 * kSolveShare * budget, deadline);
    if (result.status == PlanStatus::kOk) return result;
  }
  const double spent_ms = std::chrono::duration<double, std::milli>(Clock::now() - begin).count();
  if (Clock::now() <= deadline) {  // else no time is left for the attempt without the margin
    result = ompl_attempt(k, map, limits, start_state, goal, options, 0.0,
                          std::max(1.0, kSolveShare * budget - spent_ms), deadline);
  }
  result.planning_time_ms = std::chrono::duration<double, std::milli>(Clock::now() - begin).count();
  return result;
}

LatticeOmplPlanner::LatticeOmplPlanner(const ob::SpaceInformationPtr& si, const FlatConstants& k,
                                       const PlanningMap& map, const PrimitiveLibrary& library, PlannerOptions options)
    : ob::Planner(si, "FlatnavLattice"), k_(k), map_(map), library_(library), options_(options) {
  specs_.approximateSolutions = false;
  specs_.optimizingPaths = options_.anytime;
  specs_.directed = true;
}

void LatticeOmplPlanner::clear() {
  ob::Planner::clear();
  last_ = {};
}

ob::PlannerStatus LatticeOmplPlanner::solve(const ob::PlannerTerminationCondition& ptc) {
  checkValidity();
  const ob::State* start_state = pis_.nextStart();
  if (!start_state) return ob::PlannerStatus::INVALID_START;
  const ob::StateSpacePtr& space = si_->getStateSpace();
  const std::array<double, 2> start = xy_of(space, start_state);
  std::array<double, 2> goal_xy{};
  const ob::GoalPtr& goal = pdef_->getGoal();
  if (auto* g = dynamic_cast<ob::GoalState*>(goal.get())) {
    goal_xy = xy_of(space, g->getState());
  } else if (auto* region = dynamic_cast<ob::GoalSampleableRegion*>(goal.get())) {
    ob::ScopedState<> sample(space);
    region->sampleGoal(sample.get());
    goal_xy = xy_of(space, sample.get());
  } else {
    return ob::PlannerStatus::UNRECOGNIZED_GOAL_TYPE;
  }
  PlanningProblem problem = planning_problem(at_rest(start), goal_xy);
  // OMPL's termination condition governs the query: no budget of its own.
  problem.termination.time_budget_ms = std::numeric_limits<double>::infinity();
  problem.termination.stop_requested = [&ptc] { return ptc(); };
  last_ = plan_on_lattice(k_, map_, library_, problem, options_);
  switch (last_.status) {
    case PlanStatus::kOk: break;
    case PlanStatus::kStartInCollision: return ob::PlannerStatus::INVALID_START;
    case PlanStatus::kGoalInCollision: return ob::PlannerStatus::INVALID_GOAL;
    case PlanStatus::kBudgetExhausted: return ob::PlannerStatus::TIMEOUT;
    default: return ob::PlannerStatus::ABORT;
  }
  auto path = std::make_shared<og::PathGeometric>(si_);
  ob::ScopedState<> state(space);
  for (const TrajectorySample& s : sample_trajectory(k_, last_.chain, path_step_s)) {
    set_xy(space, state.get(), {s.x.x_m, s.y.x_m});
    path->append(state.get());
  }
  // The problem's own checkers have the last word (they may know more than the map, a keep-out zone
  // say): a plan through a state or motion they reject is no solution.
  bool accepted = true;
  for (std::size_t i = 0; i < path->getStateCount() && accepted; ++i) {
    accepted =
        si_->isValid(path->getState(i)) && (i == 0 || si_->checkMotion(path->getState(i - 1), path->getState(i)));
  }
  if (!accepted) {
    OMPL_WARN("%s: the plan passes a state or motion the problem's validity checker rejects", getName().c_str());
    last_.status = PlanStatus::kRejectedByChecker;
    last_.chain = {};
    return ob::PlannerStatus::ABORT;
  }
  pdef_->addSolutionPath(path, false, 0.0, getName());
  return ob::PlannerStatus::EXACT_SOLUTION;
}

}  // namespace flatnav
