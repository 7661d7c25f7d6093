#include "flatnav/nav/navigator.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string_view>
#include <utility>

#include "flatnav/control/reference.hpp"
#include "flatnav/maps/collision.hpp"
#include "flatnav/planner/replan.hpp"
#include "flatnav/primitives/lattice.hpp"

namespace flatnav {
namespace {

using Clock = std::chrono::steady_clock;
constexpr double kSettle_s = 0.5;           // after a stop, before planning again ...
constexpr double kSettledSpeed_mps = 0.05;  // ... once this slow,
constexpr double kMaxSettle_s = 3.0;        // or this long after the stop
constexpr double kMinReplanGap_s = 0.3;
// Slower than this, a new goal is planned from rest where the robot stands (the balancer holds it).
constexpr double kMovingSpeed_mps = 0.05;

double ms_since(Clock::time_point begin) {
  return std::chrono::duration<double, std::milli>(Clock::now() - begin).count();
}

/// Which tracking error set the detector off (the first that is past its threshold).
const char* disturbance_reason(const PlanarState& ref, const PlanarState& m, const DisturbanceThresholds& o) {
  if (std::hypot(ref.x.x_m - m.x.x_m, ref.y.x_m - m.y.x_m) > o.position_error_m) return "position error";
  if (std::hypot(ref.x.lean_rad - m.x.lean_rad, ref.y.lean_rad - m.y.lean_rad) > o.lean_error_rad) return "lean error";
  return "velocity error";
}

double speed_of(const PlanarState& s) { return std::hypot(s.x.v_mps, s.y.v_mps); }

}  // namespace

NavigationWorld::NavigationWorld(const Robot& robot, OccupancyGrid grid, PrimitiveLibrary library,
                                 double tracking_margin_m)
    : robot_(robot), grid_(std::move(grid)), library_(std::move(library)), tracking_margin_m_(tracking_margin_m) {
  const auto begin = Clock::now();
  field_ = std::make_unique<ClearanceField>(grid_);
  planning_ = std::make_unique<PlanningMap>(*field_, planning_radius_m());
  setup_ms_ = ms_since(begin);
}

NavigationWorld::NavigationWorld(const Robot& robot, OccupancyGrid grid, ClearanceField field, PrimitiveLibrary library,
                                 double tracking_margin_m)
    : robot_(robot), grid_(std::move(grid)), library_(std::move(library)), tracking_margin_m_(tracking_margin_m) {
  if (field.width() != grid_.width || field.height() != grid_.height)
    throw std::invalid_argument("the clearance field is not the grid's size");
  const auto begin = Clock::now();
  field_ = std::make_unique<ClearanceField>(std::move(field));
  planning_ = std::make_unique<PlanningMap>(*field_, planning_radius_m());
  setup_ms_ = ms_since(begin);
}

Response respond_to_disturbance(const NavigationWorld& world, const Chain& plan, double t_plan_s, const PlanarState& m,
                                bool stopping) {
  const auto begin = Clock::now();
  Response out;
  out.replan = {t_plan_s, {m.x.x_m, m.y.x_m}};
  const Limits& limits = world.limits();
  // Rejoining a stop would drive back to where the first stop ended: stop again from here instead.
  const Rejoin rejoin =
      stopping ? Rejoin{} : rejoin_plan(world.constants(), world.planning_map(), plan, t_plan_s, m, limits);
  if (rejoin.status == RecoveryStatus::kOk) {
    out.plan = rejoin.chain;
    out.replan.emergency = rejoin.emergency;
  } else {
    const CheckedStop stop =
        map_checked_stop(world.constants(), world.planning_map(), m, limits, world.robot().footprint_radius_m());
    out.replan.kind = ReplanKind::kStop;
    out.replan.recovery = stop.status;
    out.replan.emergency = stop.emergency;
    if (stop.status == RecoveryStatus::kOk) {
      out.plan = stop.chain;
      out.plan.start_time_s = t_plan_s;
    }
  }
  out.replan.time_ms = ms_since(begin);
  return out;
}

std::shared_ptr<PlanningWorker> make_planning_worker(const NavigationWorld& world, const PlannerOptions& options,
                                                     LibraryTablesPtr tables) {
  return std::make_shared<PlanningWorker>(
      std::make_unique<WorldSearcher>(world, options, navigator_termination(), std::move(tables)), world.constants());
}

Navigator::Navigator(const NavigationWorld& world, const std::array<double, 2>& goal_m, const NavigatorOptions& options,
                     std::shared_ptr<PlanningWorker> worker)
    : world_(world),
      goal_m_(goal_m),
      options_(options),
      worker_(worker ? std::move(worker) : make_planning_worker(world, options.planner)),
      detector_(options.replan) {}

void Navigator::request(const PlanarState& start, double adopt_at_s, bool moving, bool from_rest, const char* reason,
                        double budget_ms, long max_expansions, std::shared_ptr<const Chain> rejoin,
                        PlanningWorker::Wake wake) {
  SearchRequest r;
  r.id = worker_->next_id();
  r.start = start;
  r.start_time_s = adopt_at_s;
  r.goal_m = goal_m_;
  r.budget_ms = budget_ms;
  r.max_expansions = max_expansions;
  r.from_rest = from_rest;
  r.rejoin = std::move(rejoin);
  worker_->submit(r, wake);
  pending_ = Pending{r.id, adopt_at_s, moving, reason};
  answer_.reset();
}

PlanResult Navigator::wait_and_follow(double t_plan_s) {
  SearchAnswer answer = worker_->wait_for(pending_->id);
  pending_.reset();
  if (answer.result.status == PlanStatus::kOk) {
    answer.result.chain.start_time_s = t_plan_s;
    follow(answer.result.chain, std::move(*answer.reference));
  }
  answer.result.planning_time_ms = answer.search_ms;
  return std::move(answer.result);
}

PlanResult Navigator::plan_from_rest(const std::array<double, 2>& position_m, double t_plan_s) {
  request(at_rest(position_m), t_plan_s, false, true, "from rest", options_.termination.time_budget_ms,
          options_.termination.max_expansions);
  return wait_and_follow(t_plan_s);
}

PlanResult Navigator::plan_from_state(const PlanarState& measured, double t_plan_s) {
  if (speed_of(measured) < kMovingSpeed_mps) return plan_from_rest({measured.x.x_m, measured.y.x_m}, t_plan_s);
  const auto begin = std::chrono::steady_clock::now();
  request(measured, t_plan_s, false, false, "new goal", options_.termination.time_budget_ms,
          options_.termination.max_expansions);
  PlanResult moving = wait_and_follow(t_plan_s);
  if (moving.status == PlanStatus::kOk) return moving;
  // From rest where it is, in what is left of the budget.
  const double left_ms = options_.termination.time_budget_ms - ms_since(begin);
  request(at_rest({measured.x.x_m, measured.y.x_m}), t_plan_s, false, true, "from rest", left_ms,
          options_.termination.max_expansions);
  PlanResult from_rest = wait_and_follow(t_plan_s);
  from_rest.planning_time_ms = ms_since(begin);
  return from_rest;
}

void Navigator::request_goal(const std::array<double, 2>& goal_m, const PlanarState& measured, double t_plan_s,
                             PlanningWorker::Wake wake) {
  goal_m_ = goal_m;
  has_goal_ = true;
  goal_plan_.reset();  // to the old goal: no rejoining it
  lost_ = false;
  const double budget_ms = options_.termination.time_budget_ms;
  if (reference_ && !stopping_) {
    const double adopt_s = t_plan_s + options_.search_horizon_s;
    request(reference_->at(adopt_s), adopt_s, true, false, "new goal", options_.moving_search_budget_ms,
            options_.termination.max_expansions, nullptr, wake);
  } else if (reference_ || speed_of(measured) < kMovingSpeed_mps) {
    // Standing (or stopping): from where the reference ends at rest, or where the robot stands.
    const PlanarState at = reference_ ? reference_->at(reference_->end_time_s()) : measured;
    request(at_rest({at.x.x_m, at.y.x_m}), t_plan_s, false, true, "new goal", budget_ms,
            options_.termination.max_expansions, nullptr, wake);
  } else {
    request(measured, t_plan_s, false, false, "new goal", budget_ms, options_.termination.max_expansions, nullptr,
            wake);
  }
}

void Navigator::cancel_goal(const PlanarState& at) {
  pending_.reset();
  answer_.reset();
  lost_ = false;
  has_goal_ = false;
  const PlanarState end = reference_ ? reference_->at(plan_end_s()) : at;
  goal_m_ = {end.x.x_m, end.y.x_m};
}

RecoveryStatus Navigator::stop(double t_plan_s, const PlanarState& measured) {
  const Limits& limits = world_.limits();
  CheckedStop braking = map_checked_stop(world_.constants(), world_.planning_map(), measured, limits,
                                         world_.robot().footprint_radius_m());
  if (braking.status != RecoveryStatus::kOk) return braking.status;
  braking.chain.start_time_s = t_plan_s;
  plan_ = std::move(braking.chain);
  reference_ = Reference::from_chain(plan_, world_.constants());
  stopping_ = true;
  emergency_until_s_ = braking.emergency ? std::numeric_limits<double>::infinity() : -1.0;
  last_replan_s_ = t_plan_s;
  cancel_goal(measured);
  return RecoveryStatus::kOk;
}

void Navigator::follow(Chain plan, Reference reference) {
  plan_ = std::move(plan);
  goal_plan_ = std::make_shared<const Chain>(plan_);
  reference_ = std::move(reference);
  stopping_ = lost_ = false;
  emergency_until_s_ = -1.0;
}

double Navigator::plan_end_s() const { return plan_.start_time_s + plan_.duration_s(); }

void Navigator::request_from_plan_end(const char* reason) {
  const PlanarState end = reference_->at(plan_end_s());
  request(at_rest({end.x.x_m, end.y.x_m}), plan_end_s(), false, true, reason, options_.termination.time_budget_ms,
          options_.termination.max_expansions);
}

void Navigator::retry_moving(double t_plan_s) {
  const Pending late = *pending_;
  pending_.reset();
  answer_.reset();
  const double adopt_s = t_plan_s + options_.search_horizon_s;
  if (late.attempt < kMovingAttempts && adopt_s < plan_end_s()) {
    request(reference_->at(adopt_s), adopt_s, true, false, late.reason, options_.moving_search_budget_ms,
            options_.termination.max_expansions, stopping_ ? goal_plan_ : nullptr);
    pending_->attempt = late.attempt + 1;
  } else if (!stopping_) {
    request_from_plan_end(late.reason);  // a new goal whose moving plans keep coming late
  }
  // A stop's moving plans coming late: the stop runs to rest, and a search from rest follows.
}

void Navigator::take_answer(double t_plan_s, NavigatorStep& step) {
  if (!pending_) return;
  if (!answer_) {
    if (std::optional<SearchAnswer> got = worker_->poll(); got && got->id == pending_->id) answer_ = std::move(got);
  }
  if (t_plan_s < pending_->adopt_at_s) return;  // not yet the hand-over
  if (!answer_ && options_.lockstep) {
    const auto begin = std::chrono::steady_clock::now();
    answer_ = worker_->wait_for(pending_->id);
    step.waited_ms = ms_since(begin);
  }
  const double period_s = 1.0 / world_.robot().model().control_rate_hz;
  if (pending_->moving && t_plan_s > pending_->adopt_at_s + 1.5 * period_s) {
    // A real clock: the hand-over passed before the answer came. Taken over now, the plan would
    // start from a state the reference has left: dropped, and asked for again further on.
    step.replan = Replan{.t_s = t_plan_s,
                         .kind = ReplanKind::kSearch,
                         .search_status = PlanStatus::kBudgetExhausted,
                         .reason = pending_->reason,
                         .late = true};
    retry_moving(t_plan_s);
    return;
  }
  if (!answer_) return;  // the hand-over is this step or the next: a little longer
  const Pending pending = *pending_;
  pending_.reset();
  PlanResult& result = answer_->result;
  step.replan = Replan{.t_s = t_plan_s,
                       .kind = ReplanKind::kSearch,
                       .search_status = result.status,
                       .time_ms = answer_->search_ms,
                       .reason = pending.reason};
  last_replan_s_ = t_plan_s;
  if (result.status != PlanStatus::kOk) {
    answer_.reset();
    if (!pending.moving) {
      lost_ = true;  // nowhere to go from here: stand, and try again later
      next_search_s_ = t_plan_s + options_.retry_search_s;
    } else if (!stopping_ && reference_) {
      request_from_plan_end(pending.reason);  // a new goal with no plan from the moving state
    }
    return;
  }
  const double braking_s = result.braking_s;
  if (!pending.moving && t_plan_s > pending.adopt_at_s) {
    // From rest, taken over late: the robot still stands where the plan starts, so it starts now.
    result.chain.start_time_s = t_plan_s;
    answer_->reference->start_at(t_plan_s);
  }
  follow(std::move(result.chain), std::move(answer_->reference).value());
  answer_.reset();
  if (braking_s > 0.0) emergency_until_s_ = pending.adopt_at_s + braking_s;
}

void Navigator::answer_disturbance(double t_plan_s, const PlanarState& m, NavigatorStep& step) {
  const Response response = respond_to_disturbance(world_, plan_, t_plan_s, m, stopping_);
  step.replan = response.replan;
  step.replan->reason = disturbance_reason(reference_->at(t_plan_s), m, options_.replan);
  last_replan_s_ = t_plan_s;
  if (!response.replan.ok()) return;
  plan_ = response.plan;
  reference_ = Reference::from_chain(plan_, world_.constants());
  if (response.replan.kind == ReplanKind::kRejoin) goal_plan_ = std::make_shared<const Chain>(plan_);
  // Pushed again while stopping, the answer is a new stop; the first stop's lean limit still holds.
  const bool was_stopping = stopping_;
  stopping_ = response.replan.kind == ReplanKind::kStop;
  const double emergency_until_s = !response.replan.emergency ? -1.0
                                   : stopping_                ? std::numeric_limits<double>::infinity()
                                                              : t_plan_s + plan_.segments.front().duration_s();
  emergency_until_s_ = was_stopping ? std::max(emergency_until_s_, emergency_until_s) : emergency_until_s;
  lost_ = false;
  if (!stopping_ || !has_goal_) {
    pending_.reset();  // a search under way started from a reference that is no longer followed
    answer_.reset();
    return;
  }
  // Carry on rather than stand: a plan from where the stop will be, taken over there.
  const double adopt_s = t_plan_s + options_.search_horizon_s;
  if (adopt_s < plan_end_s()) {
    request(reference_->at(adopt_s), adopt_s, true, false, "moving", options_.moving_search_budget_ms,
            options_.termination.max_expansions, goal_plan_);
  }
}

NavigatorStep Navigator::respond(double t_plan_s, const PlanarState& m) {
  NavigatorStep step;
  take_answer(t_plan_s, step);
  if (step.replan) step.replan->position_m = {m.x.x_m, m.y.x_m};
  if (!reference_) return step;  // no plan yet: stand
  // Checked every step (the noise floor follows every step), acted on only kMinReplanGap_s apart.
  const bool disturbed = detector_.disturbed(reference_->at(t_plan_s), m, t_plan_s);
  if (t_plan_s - last_replan_s_ > kMinReplanGap_s && disturbed) answer_disturbance(t_plan_s, m, step);
  const double stop_end_s = plan_end_s();
  const bool settled = speed_of(m) < kSettledSpeed_mps || t_plan_s > stop_end_s + kMaxSettle_s;
  if (has_goal_ && stopping_ && !pending_ && t_plan_s > stop_end_s + kSettle_s && settled &&
      t_plan_s >= next_search_s_) {
    // Stopped and settled (the balancer absorbs the last mm/s), no moving plan: search from rest at the
    // stop's end, where the robot stands on it (so the plan takes over without a jump). The lattice
    // is capped lower than for a first plan, so the grid path's keyframes come sooner.
    const long cap = std::min(options_.termination.max_expansions, options_.replan_max_expansions);
    const double adopt_s = t_plan_s + options_.search_horizon_s;
    const PlanarState end = reference_->at(stop_end_s);
    request(at_rest({end.x.x_m, end.y.x_m}), adopt_s, false, true, lost_ ? "retry" : "from rest",
            options_.termination.time_budget_ms, cap);
    last_replan_s_ = t_plan_s;
  }
  step.reference = reference_->at(t_plan_s);
  step.lean_command_limit_rad =
      t_plan_s < emergency_until_s_ ? world_.limits().recovery_command_lean_rad() : world_.limits().command_lean_rad();
  step.stopping = stopping_;
  step.tracking = true;
  return step;
}

bool Navigator::arrived(double t_plan_s, const PlanarState& state) const {
  return reference_ && !stopping_ && !pending_ && t_plan_s > plan_end_s() &&
         std::hypot(state.x.x_m - goal_m_[0], state.y.x_m - goal_m_[1]) < options_.goal_tolerance_m &&
         speed_of(state) < kSettledSpeed_mps;
}

double Navigator::give_up_time_s() const { return plan_end_s() + options_.overtime_s; }

int StepTimes::bin_of(double us) {
  if (!(us >= 0.0)) return 0;
  if (us < 100.0) return static_cast<int>(us * 10.0);
  if (us < 10000.0) return kFine + static_cast<int>((us - 100.0) / 10.0);
  if (us < 1e6) return kFine + kMedium + static_cast<int>((us - 10000.0) / 1000.0);
  return kBins - 1;
}

double StepTimes::upper_edge_us(int bin) {
  if (bin < kFine) return 0.1 * (bin + 1);
  if (bin < kFine + kMedium) return 100.0 + 10.0 * (bin - kFine + 1);
  if (bin < kBins - 1) return 10000.0 + 1000.0 * (bin - kFine - kMedium + 1);
  return HUGE_VAL;
}

void StepTimes::add(double us) {
  ++count_;
  max_us_ = std::max(max_us_, us);
  ++bins_[bin_of(us)];
}

double StepTimes::percentile_us(double q) const {
  const double needed = q * static_cast<double>(count_);
  long seen = 0;
  for (int i = 0; i < kBins; ++i) {
    seen += bins_[i];
    if (seen > 0 && seen >= needed) return std::min(upper_edge_us(i), max_us_);
  }
  return max_us_;
}

std::vector<std::pair<int, std::uint32_t>> StepTimes::nonzero_bins() const {
  std::vector<std::pair<int, std::uint32_t>> out;
  for (int i = 0; i < kBins; ++i)
    if (bins_[i] != 0) out.emplace_back(i, bins_[i]);
  return out;
}

void StepTimes::add_bin(int bin, std::uint32_t count) {
  if (bin < 0 || bin >= kBins) return;
  bins_[bin] += count;
  count_ += count;
}

void StepTimes::merge(const StepTimes& other) {
  for (int i = 0; i < kBins; ++i) bins_[i] += other.bins_[i];
  count_ += other.count_;
  max_us_ = std::max(max_us_, other.max_us_);
}

}  // namespace flatnav
