#pragma once
// Searches off the control thread. A PlanningWorker runs one search at a time on a thread of its
// own for a navigator whose control step never waits for one: the step hands a request to the
// worker's mailbox and, steps later, takes the answer out of it. The mailbox is a pair of slots
// under a mutex that either side holds only to move a request or an answer in or out; the
// control side only ever try-locks it to take an answer. A Searcher is what the worker runs:
// WorldSearcher is flatnav's own (the lattice planner of one NavigationWorld), and tests put in
// others (a searcher that sleeps, say).

#include <array>
#include <atomic>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>

#include "flatnav/control/reference.hpp"
#include "flatnav/nav/detail/pi_mutex.hpp"
#include "flatnav/planner/lattice_planner.hpp"

namespace flatnav {

class NavigationWorld;

/// One search: a plan from `start` to a goal at rest, within a budget.
/// The navigator's searches: Termination's budget, and a lattice cap of 3000 expansions: where
/// braking distances leave the lattice only its slow primitives, the grid path's keyframes come
/// sooner than a long search's.
[[nodiscard]] inline Termination navigator_termination() {
  Termination termination;
  termination.max_expansions = 3000;
  return termination;
}

struct SearchRequest {
  long id = 0;                ///< The navigator's; the answer carries it back.
  PlanarState start{};        ///< The plan's chain starts here, at t = 0 of its own clock.
  double start_time_s = 0.0;  ///< Where the answer's chain and reference start on the navigator's clock.
  std::array<double, 2> goal_m{};
  double budget_ms = 0.0;   ///< A deadline from when the worker takes the request up.
  long max_expansions = 0;  ///< The lattice's cap for this search; 0: the searcher's own termination's.
  bool from_rest = false;   ///< The robot stands at `start`: it may step out of the tracking margin first.
  /// The plan to this goal the robot followed before it was pushed (on the navigator's clock): the
  /// searcher first tries to rejoin it from `start` (braking within the limits first when `start` is
  /// past them), which reuses its route, before it searches anew. None: search.
  std::shared_ptr<const Chain> rejoin;
};

/// The answer to a request: the plan, and, when it is ok, the plan ready to follow (built on the
/// worker, so that adopting it is a move on the control thread).
struct SearchAnswer {
  long id = 0;
  PlanResult result;
  std::optional<Reference> reference;
  double search_ms = 0.0;  ///< The search's own wall time, on the worker.
};

/// What a worker runs: a plan for a request. Called on the worker's thread only. `cancelled` turns
/// true when the answer is no longer wanted (a newer request, or the worker is closing): a search
/// should end soon after.
class Searcher {
 public:
  virtual ~Searcher() = default;
  [[nodiscard]] virtual PlanResult search(const SearchRequest& request, const std::atomic<bool>& cancelled) = 0;
};

/// flatnav's searcher for a navigator: the lattice planner of one world, kept from search to search
/// (its tables, workspaces and the goal distance of the last goal), with the navigator's planner
/// options. A moving start first tries to rejoin the plan it was pushed off (request.rejoin); a
/// start past the speed or lean limit brakes back within them first (within the emergency lean); a
/// robot standing inside the tracking margin (a stop may end there) or cut off from the goal in a
/// pocket of it steps out first. The world must outlive it.
class WorldSearcher final : public Searcher {
 public:
  /// `termination` gives the budget and the cap of a request that leaves them 0. `tables`: the
  /// world's library's, shared (null: built here).
  WorldSearcher(const NavigationWorld& world, const PlannerOptions& options,
                const Termination& termination = navigator_termination(), LibraryTablesPtr tables = nullptr);
  [[nodiscard]] PlanResult search(const SearchRequest& request, const std::atomic<bool>& cancelled) override;

 private:
  [[nodiscard]] PlanResult search_from_rest(const PlanningProblem& problem);
  /// The rejoin of `plan` (on the navigator's clock) from `from` at t_s; none when none fits.
  [[nodiscard]] std::optional<PlanResult> rejoin(const Chain& plan, const PlanarState& from, double t_s);
  const NavigationWorld& world_;
  PlannerOptions options_;
  Termination termination_;
  LatticePlanner planner_;
};

/// The worker thread and its mailbox. Constructed with its searcher; the destructor cancels a
/// search under way, waits for it and joins. The thread runs at the normal scheduling priority
/// (SCHED_OTHER) whatever its creator's, so a control thread on a real-time policy may create it.
class PlanningWorker {
 public:
  PlanningWorker(std::unique_ptr<Searcher> searcher, const FlatConstants& k);
  ~PlanningWorker();
  PlanningWorker(const PlanningWorker&) = delete;
  PlanningWorker& operator=(const PlanningWorker&) = delete;

  /// A request id no other request to this worker had (the navigators sharing a worker draw theirs
  /// here, so that an answer to one is never taken for another's).
  [[nodiscard]] long next_id() { return next_id_.fetch_add(1) + 1; }
  /// When a submit wakes the worker: at once, or at the caller's wake() (a caller holding a lock that
  /// a real-time thread waits for wakes the worker after letting go: a wake-up is a system call, and
  /// on a virtual machine one took milliseconds at times). A worker that is awake anyway (searching,
  /// or not yet waiting) takes a kLater request without the wake-up.
  enum class Wake { kNow, kLater };
  /// Queues a request. It replaces a queued one the worker has not taken up, and cancels a search
  /// under way (a newer request supersedes it: its answer would be for an id no longer wanted).
  void submit(const SearchRequest& request, Wake wake = Wake::kNow);
  /// Wakes the worker for a request submitted with Wake::kLater.
  void wake();
  /// The latest answer, if one is there, without waiting: nullopt also while the worker holds the
  /// mailbox this instant (the caller looks again at its next step).
  [[nodiscard]] std::optional<SearchAnswer> poll();
  /// Waits for the answer to `id`, which was submitted (a lockstep simulation, whose clock stands
  /// still meanwhile); answers to other ids that arrive first are dropped.
  [[nodiscard]] SearchAnswer wait_for(long id);
  /// True while a request is queued or a search is under way.
  [[nodiscard]] bool busy();

 private:
  void run();

  std::unique_ptr<Searcher> searcher_;
  FlatConstants constants_;
  std::atomic<long> next_id_{0};
  // Priority-inheriting: a real-time control thread submits and polls, the worker runs at the normal
  // priority, and a submit must not wait behind the worker's preemption.
  detail::PiMutex mutex_;
  std::condition_variable_any wake_;      // the worker: a request, or stop
  std::condition_variable_any answered_;  // wait_for: an answer
  std::optional<SearchRequest> request_;
  std::optional<SearchAnswer> answer_;
  bool searching_ = false;
  bool stop_ = false;
  std::atomic<bool> cancel_{false};  // for the search under way
  std::thread thread_;               // last: started once everything above is constructed
};

}  // namespace flatnav
