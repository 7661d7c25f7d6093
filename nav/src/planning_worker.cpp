#include "flatnav/nav/planning_worker.hpp"

#include <pthread.h>
#include <sched.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "flatnav/maps/collision.hpp"
#include "flatnav/nav/navigator.hpp"
#include "flatnav/planner/replan.hpp"
#include "flatnav/primitives/lattice.hpp"

namespace flatnav {
namespace {

using Clock = std::chrono::steady_clock;

/// A rest-to-rest step and where it ends.
struct Step {
  PlanarSegment segment;
  std::array<double, 2> end_m{};
};

/// A stop may end inside the tracking margin (the last resort only keeps the bare footprint clear),
/// where a search refuses the start, or in a pocket beside an obstacle where the footprint with its
/// margin fits but is cut off from the goal. A rest-to-rest step from there, at the normal limits, to
/// a point that keeps the margin and lies in the goal's component of the footprint grid: on the
/// nearest ring (0.05 to 0.4 m, 16 directions) that has one, the first whose step keeps the bare
/// footprint clear of the map.
std::optional<Step> step_out_of_margin(const NavigationWorld& w, const std::array<double, 2>& p,
                                       const std::array<double, 2>& goal_m, const Deadline& deadline) {
  const int goal_component = w.planning_map().component(goal_m[0], goal_m[1]);
  const FlatConstants& k = w.constants();
  const ChainLimits& limits = w.limits().normal;
  for (double ring_m : {0.05, 0.1, 0.15, 0.2, 0.3, 0.4}) {
    for (int i = 0; i < 16; ++i) {
      if (deadline.passed()) return std::nullopt;
      const std::array<double, 2> to{p[0] + ring_m * std::cos(M_PI / 8 * i), p[1] + ring_m * std::sin(M_PI / 8 * i)};
      if (!w.field().footprint_free(to[0], to[1], w.planning_radius_m())) continue;
      if (w.planning_map().component(to[0], to[1]) != goal_component) continue;
      const Regenerated step =
          shortest_primitive(k, at_rest(p), to, {0.0, 0.0}, limits.lean_limit_rad, limits.speed_limit_mps, 1.0);
      if (step.status != SolveStatus::kOk) continue;
      if (check_collision(w.field(), Chain{{step.segment}, 0.0}, k, w.robot().footprint_radius_m()).collision_free) {
        return Step{step.segment, to};
      }
    }
  }
  return std::nullopt;
}

}  // namespace

WorldSearcher::WorldSearcher(const NavigationWorld& world, const PlannerOptions& options,
                             const Termination& termination, LibraryTablesPtr tables)
    : world_(world),
      options_(options),
      termination_(termination),
      planner_(world.constants(), world.planning_map(), world.library(), options, std::move(tables)) {}

PlanResult WorldSearcher::search(const SearchRequest& request, const std::atomic<bool>& cancelled) {
  PlanningProblem problem;
  problem.limits = world_.limits();
  problem.goal.position_m = request.goal_m;
  problem.termination = termination_;
  if (request.budget_ms > 0.0) problem.termination.time_budget_ms = request.budget_ms;
  if (request.max_expansions > 0) problem.termination.max_expansions = request.max_expansions;
  problem.termination.stop_requested = [&cancelled] { return cancelled.load(std::memory_order_relaxed); };
  if (request.from_rest) {
    problem.start = at_rest({request.start.x.x_m, request.start.y.x_m});
    return search_from_rest(problem);
  }
  // Past the limits: braking back within them first, once, whether a rejoin or a search goes on.
  const Limits& limits = world_.limits();
  std::optional<BrakingPrefix> prefix;
  if (!within_limits(request.start, limits.normal)) {
    prefix = brake_into_limits(world_.constants(), world_.planning_map(), request.start, limits);
    if (!prefix) {
      PlanResult none;
      none.status = PlanStatus::kStartPastLimits;
      return none;
    }
  }
  problem.start = prefix ? prefix->end : request.start;
  const double from_s = request.start_time_s + (prefix ? prefix->chain.duration_s() : 0.0);
  std::optional<PlanResult> rejoined;
  if (request.rejoin) rejoined = rejoin(*request.rejoin, problem.start, from_s);
  PlanResult onward = rejoined ? std::move(*rejoined) : planner_.plan(problem, options_);
  return prefix ? after_braking(world_.constants(), *prefix, std::move(onward)) : onward;
}

std::optional<PlanResult> WorldSearcher::rejoin(const Chain& plan, const PlanarState& from, double t_s) {
  const auto begin = Clock::now();
  const FlatConstants& k = world_.constants();
  const Limits& limits = world_.limits();
  Rejoin back = rejoin_plan(k, world_.planning_map(), plan, t_s, from, limits);
  if (back.status != RecoveryStatus::kOk) return std::nullopt;
  // rejoin_plan checked its segment, and the old plan's rest was checked when it was planned: this
  // check of the whole gives the answer's clearance (and holds should the map's check have changed).
  const CollisionReport check = check_collision(world_.field(), back.chain, k, world_.planning_radius_m());
  if (!check.collision_free) return std::nullopt;
  PlanResult result;
  result.limits = limits.normal;
  result.status = PlanStatus::kOk;
  result.chain = std::move(back.chain);
  result.chain.start_time_s = 0.0;
  result.min_clearance_m = check.min_clearance_m;
  result.smoothed = true;
  result.planning_time_ms = std::chrono::duration<double, std::milli>(Clock::now() - begin).count();
  return result;
}

PlanResult WorldSearcher::search_from_rest(const PlanningProblem& problem) {
  const auto begin = Clock::now();
  const std::array<double, 2> position_m{problem.start.x.x_m, problem.start.y.x_m};
  const std::array<double, 2>& goal_m = problem.goal.position_m;
  const Deadline deadline = Deadline::after_ms(problem.termination.time_budget_ms, begin);
  PlanResult result = planner_.plan(problem, options_);
  const bool cut_off =
      result.status == PlanStatus::kGoalUnreachable && world_.planning_map().component(goal_m[0], goal_m[1]) != 0;
  if (result.status != PlanStatus::kStartInCollision && !cut_off) return result;
  // Stopped inside the tracking margin, or in a pocket of it: step out first, then plan from there in
  // what is left of the budget.
  const std::optional<Step> step = step_out_of_margin(world_, position_m, goal_m, deadline);
  if (!step) return result;
  PlanningProblem onward_problem = problem;
  onward_problem.start = at_rest(step->end_m);
  onward_problem.termination.time_budget_ms = deadline.remaining_ms();
  PlanResult onward = planner_.plan(onward_problem, options_);
  onward.planning_time_ms = std::chrono::duration<double, std::milli>(Clock::now() - begin).count();
  if (onward.status != PlanStatus::kOk) return onward;
  onward.chain.segments.insert(onward.chain.segments.begin(), step->segment);
  onward.keyframes_m.insert(onward.keyframes_m.begin(), position_m);
  // The step runs inside the margin: the plan's clearance is the step's, for the planning footprint.
  const CollisionReport inside =
      check_collision(world_.field(), Chain{{step->segment}, 0.0}, world_.constants(), world_.planning_radius_m());
  onward.min_clearance_m = std::min(onward.min_clearance_m, inside.min_clearance_m);
  return onward;
}

PlanningWorker::PlanningWorker(std::unique_ptr<Searcher> searcher, const FlatConstants& k)
    : searcher_(std::move(searcher)), constants_(k), thread_([this] { run(); }) {}

PlanningWorker::~PlanningWorker() {
  {
    const std::lock_guard<detail::PiMutex> lock(mutex_);
    stop_ = true;
    cancel_.store(true);
  }
  wake_.notify_all();
  thread_.join();
}

void PlanningWorker::submit(const SearchRequest& request, Wake wake) {
  {
    const std::lock_guard<detail::PiMutex> lock(mutex_);
    request_ = request;
    if (searching_) cancel_.store(true);
  }
  if (wake == Wake::kNow) wake_.notify_one();
}

void PlanningWorker::wake() { wake_.notify_one(); }

std::optional<SearchAnswer> PlanningWorker::poll() {
  const std::unique_lock<detail::PiMutex> lock(mutex_, std::try_to_lock);
  if (!lock.owns_lock() || !answer_) return std::nullopt;
  std::optional<SearchAnswer> out = std::move(answer_);
  answer_.reset();
  return out;
}

SearchAnswer PlanningWorker::wait_for(long id) {
  std::unique_lock<detail::PiMutex> lock(mutex_);
  for (;;) {
    answered_.wait(lock, [&] { return answer_.has_value(); });
    SearchAnswer out = std::move(*answer_);
    answer_.reset();
    if (out.id == id) return out;
  }
}

bool PlanningWorker::busy() {
  const std::lock_guard<detail::PiMutex> lock(mutex_);
  return searching_ || request_.has_value();
}

void PlanningWorker::run() {
  // Searches run at the normal priority whatever the creator's: a control thread on a real-time
  // policy may start the worker without its searches taking the robot's cores.
  const sched_param normal{};
  pthread_setschedparam(pthread_self(), SCHED_OTHER, &normal);
  for (;;) {
    SearchRequest request;
    {
      std::unique_lock<detail::PiMutex> lock(mutex_);
      wake_.wait(lock, [&] { return stop_ || request_.has_value(); });
      if (stop_) return;
      request = *request_;
      request_.reset();
      searching_ = true;
      cancel_.store(false);
    }
    const auto begin = Clock::now();
    SearchAnswer answer{request.id, searcher_->search(request, cancel_), std::nullopt, 0.0};
    if (answer.result.status == PlanStatus::kOk) {
      answer.result.chain.start_time_s = request.start_time_s;
      answer.reference = Reference::from_chain(answer.result.chain, constants_);
    }
    answer.search_ms = std::chrono::duration<double, std::milli>(Clock::now() - begin).count();
    std::optional<SearchAnswer> unread;  // an answer nobody took: destroyed after the lock
    {
      const std::lock_guard<detail::PiMutex> lock(mutex_);
      unread = std::move(answer_);
      answer_ = std::move(answer);
      searching_ = false;
    }
    answered_.notify_all();
  }
}

}  // namespace flatnav
