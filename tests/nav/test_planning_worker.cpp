// The navigator on a real clock, its searches on the worker thread: control steps keep their period
// while a search runs, the robot follows what it has meanwhile, and a finished plan is taken over
// without a jump.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <optional>
#include <string_view>
#include <thread>

#include "../planner/planner_test_support.hpp"
#include "flatnav/io/map_readers.hpp"
#include "flatnav/nav/navigator.hpp"
#include "flatnav/sim/simulator.hpp"

namespace flatnav {
namespace {

using Clock = std::chrono::steady_clock;

const NavigationWorld& depot() {
  static const NavigationWorld world(test::kRobot, read_map_server(FLATNAV_SOURCE_DIR "/config/maps/depot.yaml"),
                                     test::library());
  return world;
}

/// flatnav's own searcher, made slow: every search sleeps first (as a slow search does, it stops early
/// when its answer is no longer wanted).
class SleepingSearcher final : public Searcher {
 public:
  SleepingSearcher(const NavigationWorld& world, const PlannerOptions& options, std::chrono::milliseconds sleep)
      : inner_(world, options), sleep_(sleep) {}
  PlanResult search(const SearchRequest& request, const std::atomic<bool>& cancelled) override {
    const auto until = Clock::now() + sleep_;
    while (Clock::now() < until && !cancelled) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    ++searches;
    return inner_.search(request, cancelled);
  }
  std::atomic<int> searches{0};

 private:
  WorldSearcher inner_;
  std::chrono::milliseconds sleep_;
};

/// What a real-clock run around a push saw.
struct RealClockRun {
  double slowest_step_ms = 0.0;  ///< The longest respond(), wall time.
  double latest_step_ms = 0.0;   ///< The most a step started after its period boundary.
  std::vector<Replan> replans;
  std::vector<NavigatorStep> steps;
  std::vector<PlanarState> measured;
  std::vector<double> t_s;
};

/// A searched plan was taken over (`reason`: from where).
bool adopted(const Replan& r, const char* reason) {
  return r.kind == ReplanKind::kSearch && r.ok() && std::string_view(r.reason) == reason;
}

/// The depot trip's first plan, then up to `seconds` of it on the wall clock at the control rate,
/// pushed at t_push_s, until half a second after a plan searched `until` is taken over: each step is
/// paced to its period boundary, as a robot's control loop is.
RealClockRun run_on_the_wall_clock(Navigator& navigator, double t_push_s, double seconds, const char* until) {
  const NavigationWorld& world = depot();
  SimulationOptions sim_options;
  sim_options.pushes = {{t_push_s, 1.0, -1.0}};
  Simulation sim(world.robot(), at_rest({2.5, 2.0}), 0.0, sim_options);
  const double period_s = world.robot().control_period_s();
  // The plan starts at t = 0; the wall-clock window begins shortly before the push.
  while (sim.time_s() < t_push_s - 0.5) {
    const NavigatorStep step = navigator.respond(sim.time_s(), sim.measured());
    sim.step(step.reference, step.lean_command_limit_rad, step.stopping);
  }
  RealClockRun run;
  const auto start = Clock::now();
  const double t0 = sim.time_s();
  std::optional<double> end_s;
  for (int i = 0; sim.time_s() < t0 + seconds && (!end_s || sim.time_s() < *end_s); ++i) {
    const auto boundary =
        start + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(i * period_s));
    std::this_thread::sleep_until(boundary);
    const auto begin = Clock::now();
    run.latest_step_ms =
        std::max(run.latest_step_ms, std::chrono::duration<double, std::milli>(begin - boundary).count());
    const NavigatorStep step = navigator.respond(sim.time_s(), sim.measured());
    run.slowest_step_ms =
        std::max(run.slowest_step_ms, std::chrono::duration<double, std::milli>(Clock::now() - begin).count());
    if (step.replan) run.replans.push_back(*step.replan);
    if (step.replan && adopted(*step.replan, until)) end_s = sim.time_s() + 0.5;
    run.steps.push_back(step);
    run.measured.push_back(sim.measured());
    run.t_s.push_back(sim.time_s());
    sim.step(step.reference, step.lean_command_limit_rad, step.stopping);
  }
  return run;
}

/// At each step that took a searched plan over: the reference's change from the step before, beyond
/// what its own velocity explains (m), and its velocity's change (m/s). A jump at a hand-over shows
/// here; a push's stop starts at the measured state and is left out.
struct HandOver {
  double position_jump_m = 0.0, velocity_jump_mps = 0.0;
  int count = 0;
};
HandOver hand_overs(const RealClockRun& run, double period_s) {
  HandOver worst;
  for (std::size_t i = 1; i < run.steps.size(); ++i) {
    const std::optional<Replan>& r = run.steps[i].replan;
    if (!r || r->kind != ReplanKind::kSearch || !r->ok()) continue;
    ++worst.count;
    const PlanarState& a = run.steps[i - 1].reference;
    const PlanarState& b = run.steps[i].reference;
    const double dx = b.x.x_m - a.x.x_m - 0.5 * (a.x.v_mps + b.x.v_mps) * period_s;
    const double dy = b.y.x_m - a.y.x_m - 0.5 * (a.y.v_mps + b.y.v_mps) * period_s;
    worst.position_jump_m = std::max(worst.position_jump_m, std::hypot(dx, dy));
    worst.velocity_jump_mps =
        std::max(worst.velocity_jump_mps, std::hypot(b.x.v_mps - a.x.v_mps, b.y.v_mps - a.y.v_mps));
  }
  return worst;
}

TEST(NavigatorOnARealClock, ASlowSearchNeverHoldsUpAControlStepAndIsTakenOverWithoutAJump) {
  const NavigationWorld& world = depot();
  NavigatorOptions options;
  options.planner = closed_loop_planner_options(world.robot());
  // Each search sleeps 100 ms, under the 0.2 s hand-over: the moving plan is there in time.
  auto searcher = std::make_unique<SleepingSearcher>(world, options.planner, std::chrono::milliseconds(100));
  SleepingSearcher* sleeping = searcher.get();
  Navigator navigator(world, {25.0, 7.3}, options,
                      std::make_shared<PlanningWorker>(std::move(searcher), world.constants()));
  ASSERT_EQ(navigator.plan_from_rest({2.5, 2.0}, 0.0).status, PlanStatus::kOk);
  const RealClockRun run = run_on_the_wall_clock(navigator, 8.0, 10.0, "moving");
  // The step's own work is a small fraction of the 100 ms the search sleeps, and every step started
  // on its boundary give or take the scheduler of a loaded machine (a step that waited for the search
  // would be 100 ms late).
  EXPECT_LT(run.slowest_step_ms, 50.0);
  EXPECT_LT(run.latest_step_ms, 50.0);
  // Pushed too hard to rejoin: a stop, then the moving plan, taken over 0.2 s later.
  ASSERT_GE(run.replans.size(), 2u);
  EXPECT_EQ(run.replans[0].kind, ReplanKind::kStop);
  const auto adopted = std::find_if(run.replans.begin(), run.replans.end(),
                                    [](const Replan& r) { return r.kind == ReplanKind::kSearch && r.ok(); });
  ASSERT_NE(adopted, run.replans.end());
  EXPECT_STREQ(adopted->reason, "moving");
  EXPECT_NEAR(adopted->t_s - run.replans[0].t_s, options.search_horizon_s, 0.01);
  EXPECT_GE(sleeping->searches.load(), 2);  // the first plan, and the moving one
  // Meanwhile the robot followed the stop, and it never stood still: from the push on, always moving.
  for (std::size_t i = 0; i < run.steps.size(); ++i) {
    if (run.t_s[i] > run.replans[0].t_s && run.t_s[i] < adopted->t_s) {
      EXPECT_TRUE(run.steps[i].stopping) << run.t_s[i];
    }
    if (run.t_s[i] > run.replans[0].t_s) {
      EXPECT_GT(std::hypot(run.measured[i].x.v_mps, run.measured[i].y.v_mps), 0.05) << run.t_s[i];
    }
  }
  // The reference runs on through the hand-over: no jump beyond a micrometre, and its velocity changes
  // by no more than a lean-limited acceleration does in one control period.
  const HandOver handed = hand_overs(run, world.robot().control_period_s());
  EXPECT_EQ(handed.count, 1);
  EXPECT_LT(handed.position_jump_m, 1e-6);
  EXPECT_LT(handed.velocity_jump_mps,
            2.0 * world.limits().emergency_plan_lean_rad() * 9.81 * world.robot().control_period_s());
}

TEST(NavigatorOnARealClock, AMovingPlanTooLateForItsHandOverIsDroppedAndTheStopRunsToRest) {
  const NavigationWorld& world = depot();
  NavigatorOptions options;
  options.planner = closed_loop_planner_options(world.robot());
  // 400 ms: past the 0.2 s hand-over. The robot brakes to rest, then searches from rest.
  auto searcher = std::make_unique<SleepingSearcher>(world, options.planner, std::chrono::milliseconds(400));
  Navigator navigator(world, {25.0, 7.3}, options,
                      std::make_shared<PlanningWorker>(std::move(searcher), world.constants()));
  ASSERT_EQ(navigator.plan_from_rest({2.5, 2.0}, 0.0).status, PlanStatus::kOk);
  const RealClockRun run = run_on_the_wall_clock(navigator, 8.0, 15.0, "from rest");
  EXPECT_LT(run.slowest_step_ms, 50.0);
  ASSERT_GE(run.replans.size(), 3u);
  EXPECT_EQ(run.replans[0].kind, ReplanKind::kStop);
  EXPECT_EQ(run.replans[1].kind, ReplanKind::kSearch);
  EXPECT_TRUE(run.replans[1].late);
  const auto from_rest = std::find_if(run.replans.begin(), run.replans.end(),
                                      [](const Replan& r) { return r.kind == ReplanKind::kSearch && r.ok(); });
  ASSERT_NE(from_rest, run.replans.end());
  EXPECT_STREQ(from_rest->reason, "from rest");
  const HandOver handed = hand_overs(run, world.robot().control_period_s());
  EXPECT_EQ(handed.count, 1);
  EXPECT_LT(handed.position_jump_m, 1e-6);
  EXPECT_LT(handed.velocity_jump_mps, 1e-6);  // standing: the plan starts at rest where the stop ended
}

TEST(PlanningWorker, AnswersTheLatestRequestAndDropsNone) {
  const NavigationWorld& world = depot();
  PlanningWorker worker(std::make_unique<WorldSearcher>(world, closed_loop_planner_options(world.robot())),
                        world.constants());
  SearchRequest first{1, at_rest({2.5, 2.0}), 0.0, {25.0, 7.3}, 2000.0, 0, true, nullptr};
  SearchRequest second = first;
  second.id = 2, second.goal_m = {12.0, 10.5}, second.start_time_s = 5.0;
  worker.submit(first);
  worker.submit(second);  // supersedes the first, queued or under way
  const SearchAnswer answer = worker.wait_for(2);
  EXPECT_EQ(answer.id, 2);
  ASSERT_TRUE(answer.result.ok());
  ASSERT_TRUE(answer.reference.has_value());
  // The answer's reference is on the navigator's clock: it starts at the request's start time.
  EXPECT_DOUBLE_EQ(answer.reference->start_time_s(), 5.0);
  const PlanarState end = answer.reference->at(answer.reference->end_time_s());
  EXPECT_NEAR(end.x.x_m, 12.0, 1e-6);
  EXPECT_NEAR(end.y.x_m, 10.5, 1e-6);
  EXPECT_FALSE(worker.busy());
  EXPECT_FALSE(worker.poll().has_value());
}

TEST(PlanningWorker, ARequestSubmittedForLaterWaitsForTheWakeUp) {
  const NavigationWorld& world = depot();
  auto searcher = std::make_unique<SleepingSearcher>(world, closed_loop_planner_options(world.robot()),
                                                     std::chrono::milliseconds(0));
  const SleepingSearcher& counted = *searcher;
  PlanningWorker worker(std::move(searcher), world.constants());
  SearchRequest request{1, at_rest({2.5, 2.0}), 0.0, {12.0, 10.5}, 2000.0, 0, true, nullptr};
  worker.submit(request);  // answered, so that the worker is asleep, waiting for the next request
  ASSERT_TRUE(worker.wait_for(1).result.ok());
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  request.id = 2;
  worker.submit(request, PlanningWorker::Wake::kLater);
  // The sleeping worker is not woken for it: no search starts, however long (a wake-up would have
  // answered well within this: the search takes milliseconds).
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  ASSERT_EQ(counted.searches.load(), 1);
  EXPECT_FALSE(worker.poll().has_value());
  EXPECT_TRUE(worker.busy());  // queued
  worker.wake();
  const SearchAnswer answer = worker.wait_for(2);
  EXPECT_EQ(counted.searches.load(), 2);
  EXPECT_TRUE(answer.result.ok());
}

}  // namespace
}  // namespace flatnav
