#include "flatnav/planner/lattice_planner.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <queue>
#include <unordered_map>

#include "flatnav/maps/collision.hpp"
#include "flatnav/maps/distance_field.hpp"
#include "flatnav/planner/replan.hpp"
#include "flatnav/planner/trajectory_builder.hpp"
#include "grid_keyframes.hpp"

namespace flatnav {
namespace {

constexpr double kGoalVelocityTolerance_mps = 0.35;
constexpr double kMovingGoalLead_s = 1.0;              // a moving goal may be met from where it was this long before
constexpr std::uint64_t kGoalKey = ~std::uint64_t{0};  // the virtual goal every goal state connects to
constexpr double kOctileExcess = 1.0824;  // an 8-connected grid path is at most this much longer than the straight line
constexpr double kProgress_s = 0.05;      // heuristic gain that counts as progress for the stall detector
constexpr double kHold_s = 0.5;           // duration of the plan that stays (start equal to the goal)
constexpr double kHeuristicCell_m = 0.3;  // the coarse footprint grid's blocks

using Clock = std::chrono::steady_clock;

struct NodeKey {
  long ix, iy;
  int velocity;
  [[nodiscard]] std::uint64_t packed() const {
    return (std::uint64_t(ix + (1 << 23)) << 40) | (std::uint64_t(iy + (1 << 23)) << 16) | std::uint64_t(velocity);
  }
};

struct NodeInfo {
  double g = 0.0;
  float clearance_m = HUGE_VALF;  // the least footprint clearance of its path from the start, by the checks
  std::uint64_t parent = 0;
  int primitive = -1;  // from the parent; -1 at a start state
  NodeKey key{};
  bool closed = false;
  bool inconsistent = false;  // improved after it was closed (ARA*'s INCONS list)
  double h = -1.0;            // the heuristic, once computed (-1: not yet)
};

struct OpenEntry {
  double f, g;
  std::uint64_t key;
  bool exact_h = true;  // false: f used the heuristic's promise (cheap_h), h() is still to come
  /// An edge not checked yet (lazy weighted A*): primitive `primitive` from state `parent`, at the cost
  /// it has if it keeps clear of the walls by the margin (a lower bound). -1: the state's own entry.
  int primitive = -1;
  std::uint64_t parent = 0;
  bool operator<(const OpenEntry& o) const { return f > o.f; }  // min-heap
};

/// The segment translated so that it starts at (x0, y0): S gains lambda1 / r times the offset.
PlanarSegment translated(const FlatConstants& k, const PlanarSegment& s, double x0, double y0) {
  PlanarSegment out = s;
  out.x.coefficients[0] += k.lambda1 / k.radius_m * x0;
  out.y.coefficients[0] += k.lambda1 / k.radius_m * y0;
  return out;
}

int velocity_index(const std::vector<std::array<double, 2>>& velocities, const std::array<double, 2>& v) {
  int best = 0;
  double best_d = 1e300;
  for (int i = 0; i < static_cast<int>(velocities.size()); ++i) {
    const double d = std::hypot(velocities[i][0] - v[0], velocities[i][1] - v[1]);
    if (d < best_d) best_d = d, best = i;
  }
  return best;
}

}  // namespace

const char* to_string(KeyframeSource source) {
  switch (source) {
    case KeyframeSource::kLattice: return "lattice";
    case KeyframeSource::kGrid: return "grid";
    case KeyframeSource::kOmpl: return "ompl";
  }
  return "unknown";
}

PlanningMap::PlanningMap(const ClearanceField& field, double footprint_radius_m)
    // The footprint grid's margin is the continuous check's contact tolerance: a cell is free where a
    // trajectory may stand.
    : field_(&field),
      radius_m_(footprint_radius_m),
      grid_(field, footprint_radius_m, 1e-3),
      coarse_(grid_.coarsened(std::max(1, static_cast<int>(std::lround(kHeuristicCell_m / field.resolution_m()))))) {}

std::string extent_problem(const OccupancyGrid& grid, double lattice_resolution_m) {
  if (std::string why = grid_size_problem(grid.width, grid.height); !why.empty()) return "has " + why;
  const double width_m = grid.width * grid.resolution_m, height_m = grid.height * grid.resolution_m;
  const double cells = (width_m / lattice_resolution_m) * (height_m / lattice_resolution_m);
  if (cells <= kMaxLatticeCells) return {};
  char text[200];
  std::snprintf(text, sizeof text, "spans %.3g x %.3g m, %.3g cells of the planner's %.3g m: the limit is %.3g cells",
                width_m, height_m, cells, lattice_resolution_m, kMaxLatticeCells);
  return text;
}

bool collision_free(const FlatConstants& k, const PlanningMap& map, const PlanarSegment& segment) {
  return check_collision(map.field(), Chain{{segment}, 0.0}, k, map.footprint_radius_m()).collision_free;
}

namespace {

/// The lattice's clearance cost on the heuristic's coarse grid, as a lower bound: a primitive costs its
/// time x (1 + weight x the penalty of its least clearance), at least its length over the speed limit
/// x the factor of every cell it crosses (each cell charged for the clearest point in it; see h() for
/// the ends). The search then knows a goal among obstacles costs more to reach, and floods less
/// around it.
ClearanceCost heuristic_cost(const PlanningMap& map, const PlannerOptions& options) {
  if (!options.clearance_aware_heuristic || options.objective.clearance_margin_m <= 0.0 ||
      options.objective.clearance_weight <= 0.0)
    return {};
  ClearanceCost cost{&map.field(), options.objective.clearance_margin_m, options.objective.clearance_weight};
  cost.cell_slack_m = M_SQRT1_2 * map.coarse_footprint().resolution_m();
  return cost;
}

/// How close a lattice state must be to end the search: a moving goal is met from farther, about
/// where its own velocity was a second before.
double goal_tolerance(const PlanGoal& goal, const PlannerOptions& options) {
  return std::max(options.goal_tolerance_m, std::hypot(goal.velocity_mps[0], goal.velocity_mps[1]) * kMovingGoalLead_s);
}

double elapsed_ms(Clock::time_point since) {
  return std::chrono::duration<double, std::milli>(Clock::now() - since).count();
}

/// A segment that the continuous check found clear, and its least footprint clearance.
struct CheckedSegment {
  PlanarSegment segment;
  double clearance_m = 0.0;
};

/// A lattice path: the start state's connecting segment (if any), the primitives, the goal connection.
struct LatticePath {
  std::vector<NodeKey> nodes;
  std::vector<int> primitives;  // primitives[i] leads from nodes[i] to nodes[i + 1]
  std::optional<PlanarSegment> first, last;
  double cost = 0.0;
  double clearance_m = 0.0;  // the least clearance of all its segments, as each was checked
};

}  // namespace

/// What every query with one library needs of its primitives: computed once per library and shared.
struct detail::LibraryTables {
  LibraryTables(const FlatConstants& k, const PrimitiveLibrary& library)
      : velocities(lattice_velocities(library.lattice)), by_start(velocities.size()) {
    const double res = library.lattice.resolution_m;
    // Primitive velocities are lattice velocities: look them up exactly (the nearest one otherwise).
    std::map<std::array<double, 2>, int> exact;
    for (int i = 0; i < static_cast<int>(velocities.size()); ++i) exact.emplace(velocities[i], i);
    auto index_of = [&](const std::array<double, 2>& v) {
      const auto it = exact.find(v);
      return it != exact.end() ? it->second : velocity_index(velocities, v);
    };
    for (int i = 0; i < static_cast<int>(library.primitives.size()); ++i) {
      const Primitive& p = library.primitives[i];
      by_start[index_of(p.start_velocity_mps)].push_back(i);
      // Smoothness: the time a lean-limited acceleration takes for the primitive's change of velocity.
      const double dv =
          std::hypot(p.end_velocity_mps[0] - p.start_velocity_mps[0], p.end_velocity_mps[1] - p.start_velocity_mps[1]);
      velocity_change_s.push_back(dv / library.limits().accel_mps2(k.gravity_mps2));
      prepared.push_back(prepare_segment(p.segment, k));
      speeds.push_back(std::max(std::hypot(p.start_velocity_mps[0], p.start_velocity_mps[1]),
                                std::hypot(p.end_velocity_mps[0], p.end_velocity_mps[1])));
      steps.push_back({std::lround(p.displacement_m[0] / res), std::lround(p.displacement_m[1] / res),
                       index_of(p.end_velocity_mps)});
      reach_m = std::max(reach_m, std::hypot(p.displacement_m[0], p.displacement_m[1]));
    }
  }

  std::vector<std::array<double, 2>> velocities;
  std::vector<std::vector<int>> by_start;  // per lattice velocity: the primitives that leave from it
  std::vector<NodeKey> steps;              // per primitive: its lattice displacement and end velocity
  std::vector<double> speeds;              // per primitive: the larger of its end speeds
  std::vector<double> velocity_change_s;   // per primitive: |dv| over the lean-limited acceleration
  std::vector<PreparedSegment> prepared;   // per primitive: its path, ready to be checked from any cell
  double reach_m = 0.0;                    // the longest primitive displacement
};

LibraryTablesPtr build_library_tables(const FlatConstants& k, const PrimitiveLibrary& library) {
  return std::make_shared<const detail::LibraryTables>(k, library);
}

namespace {
using detail::LibraryTables;

/// A min-heap of open entries that keeps its storage when cleared.
class OpenList {
 public:
  void push(const OpenEntry& e) {
    entries_.push_back(e);
    std::push_heap(entries_.begin(), entries_.end());
  }
  [[nodiscard]] const OpenEntry& top() const { return entries_.front(); }
  void pop() {
    std::pop_heap(entries_.begin(), entries_.end());
    entries_.pop_back();
  }
  [[nodiscard]] bool empty() const { return entries_.empty(); }
  void clear() { entries_.clear(); }
  void reserve(std::size_t n) { entries_.reserve(n); }
  /// Multiplies every entry's heuristic part (f - g) by `ratio`: the search's weight changed.
  void reweight(double ratio) {
    for (OpenEntry& e : entries_) e.f = e.g + (e.f - e.g) * ratio;
    std::make_heap(entries_.begin(), entries_.end());
  }

 private:
  std::vector<OpenEntry> entries_;
};

/// The lattice states a search has seen, by packed key: the states in one array in the order they
/// were first seen, found through an open-addressing index of 16-byte slots. The index is what a
/// lookup touches at random, so it is kept small (two slots a state: 32 bytes, against a state's
/// 80); a search's states lie together. A 64 KB filter in front of the index answers most lookups of
/// states never added without reading the index. Cleared in constant time (a new epoch), so a query
/// never pays for the size of the one before. Pointers into it hold until the next insertion.
class NodeTable {
 public:
  // A planner's table: 64k index slots (1 MB) and room for the 32k states they may index (2.6 MB),
  // what most queries see, allocated and touched when the planner is built. A planner of one query
  // starts small and grows: faulting in 4 MB would cost more.
  static constexpr std::size_t kPlannerSlots = std::size_t{1} << 16;
  static constexpr std::size_t kOneQuerySlots = std::size_t{1} << 12;

  struct Entry {
    std::uint64_t first = 0;  // the key
    NodeInfo second;
  };

  /// `initial_slots`: a power of two.
  explicit NodeTable(std::size_t initial_slots) : index_(initial_slots), filter_(kFilterSize, 0) {
    entries_.resize(initial_slots / 2);  // touched now, so that no query faults its pages in
    entries_.clear();
  }
  [[nodiscard]] Entry* find(std::uint64_t key) { return find(key, mix(key)); }
  [[nodiscard]] static constexpr Entry* end() { return nullptr; }
  [[nodiscard]] std::size_t count(std::uint64_t key) { return find(key) ? 1 : 0; }
  [[nodiscard]] NodeInfo& at(std::uint64_t key) { return find(key)->second; }
  /// The state's entry, added (default) when it is not there yet.
  NodeInfo& operator[](std::uint64_t key) {
    const std::uint64_t mixed = mix(key);
    if (Entry* entry = find(key, mixed)) return entry->second;
    if (2 * (entries_.size() + 1) > index_.size()) grow();
    index_slot(key, mixed, static_cast<std::uint32_t>(entries_.size()));
    filter_[filter_slot(mixed)] = filter_epoch_;
    entries_.push_back({key, NodeInfo{}});
    return entries_.back().second;
  }
  void clear() {
    entries_.clear();
    if (++epoch_ == 0) {  // the epoch wrapped: every slot must read as empty again
      for (IndexSlot& slot : index_) slot.epoch = 0;
      epoch_ = 1;
    }
    if (++filter_epoch_ == 0) {  // every 255 queries: 64 KB cleared
      std::fill(filter_.begin(), filter_.end(), std::uint8_t{0});
      filter_epoch_ = 1;
    }
  }
  template <typename F>
  void for_each(F&& f) {
    for (Entry& entry : entries_) f(entry.second);
  }

 private:
  struct IndexSlot {
    std::uint64_t key = 0;
    std::uint32_t epoch = 0;  // live when the table's
    std::uint32_t entry = 0;  // where in entries_
  };

  [[nodiscard]] std::size_t mask() const { return index_.size() - 1; }
  /// A 64-bit mix (MurmurHash3's finalizer): its low bits place a key in the index, its high ones in
  /// the filter.
  [[nodiscard]] static std::uint64_t mix(std::uint64_t key) {
    key ^= key >> 33, key *= 0xff51afd7ed558ccdULL, key ^= key >> 33;
    return key;
  }
  [[nodiscard]] static std::size_t filter_slot(std::uint64_t mixed) {
    return static_cast<std::size_t>(mixed >> 40) & (kFilterSize - 1);
  }
  /// The key's entry (`mixed` is mix(key)), or null.
  [[nodiscard]] Entry* find(std::uint64_t key, std::uint64_t mixed) {
    if (filter_[filter_slot(mixed)] != filter_epoch_) return nullptr;  // never added in this epoch
    for (std::size_t i = mixed & mask();; i = (i + 1) & mask()) {
      const IndexSlot& slot = index_[i];
      if (slot.epoch != epoch_) return nullptr;
      if (slot.key == key) return &entries_[slot.entry];
    }
  }
  void index_slot(std::uint64_t key, std::uint64_t mixed, std::uint32_t entry) {
    std::size_t i = mixed & mask();
    while (index_[i].epoch == epoch_) i = (i + 1) & mask();
    index_[i] = {key, epoch_, entry};
  }
  void grow() {
    index_.assign(2 * index_.size(), IndexSlot{});
    epoch_ = 1;
    for (std::uint32_t i = 0; i < entries_.size(); ++i) index_slot(entries_[i].first, mix(entries_[i].first), i);
  }

  std::vector<IndexSlot> index_;
  std::vector<Entry> entries_;
  std::uint32_t epoch_ = 1;
  // In front of the index, per hashed key the epoch (mod 255) that last added a key there: a key
  // whose entry is not this epoch's was never added. Most lookups of a lazy search are of states
  // never added (the successors it only queues); they read this small array, which stays in cache,
  // instead of a slot of the large index.
  static constexpr std::size_t kFilterSize = std::size_t{1} << 16;
  std::vector<std::uint8_t> filter_;
  std::uint8_t filter_epoch_ = 1;
};

/// The search's containers, kept by the planner from query to query: cleared, not freed.
struct SearchMemory {
  explicit SearchMemory(std::size_t node_slots) : nodes(node_slots) {}
  NodeTable nodes;
  std::unordered_map<std::uint64_t, PlanarSegment> first_segments;
  std::unordered_map<std::uint64_t, int> lazy_starts;  // start states still to connect: their primitive
  OpenList open;
  std::vector<std::uint64_t> inconsistent;
  void clear() { nodes.clear(), first_segments.clear(), lazy_starts.clear(), open.clear(), inconsistent.clear(); }
};

/// Weighted A* over (lattice cell, velocity), and ARA* when asked: on each improvement the weight
/// drops, the states improved after closing (INCONS) rejoin the open list, and the search goes on
/// from where it was instead of starting over. The heuristic is the footprint grid's distance to the
/// goal (settled lazily as the search asks) over the speed limit: it follows corridors and doors.
class LatticeSearch {
 public:
  /// `deadline` ends the whole query; the search itself also ends at `search_deadline`. `distance` is
  /// the heuristic's goal distance, to this goal, on the map's coarse footprint grid; `memory` is
  /// cleared first.
  LatticeSearch(const FlatConstants& k, const PlanningMap& map, const PrimitiveLibrary& library,
                const LibraryTables& tables, SearchMemory& memory, GoalDistance& distance, const PlanGoal& goal,
                const PlannerOptions& options, const Termination& termination, const Deadline& deadline,
                const Deadline& search_deadline)
      : k_(k),
        map_(map),
        library_(library),
        tables_(tables),
        goal_(goal),
        options_(options),
        termination_(termination),
        deadline_(deadline),
        search_deadline_(search_deadline),
        res_(library.lattice.resolution_m),
        tolerance_m_(goal_tolerance(goal, options)),
        slack_m_(tolerance_m_ + 2.0 * M_SQRT2 * map.coarse_footprint().resolution_m()),
        distance_(distance),
        goal_component_(map.component(goal.position_m[0], goal.position_m[1])),
        goal_velocity_(velocity_index(tables.velocities, goal.velocity_mps)),
        nodes_(memory.nodes),
        first_segments_(memory.first_segments),
        lazy_starts_(memory.lazy_starts),
        open_(memory.open),
        inconsistent_(memory.inconsistent),
        weight_(options.heuristic_weight),
        goal_slack_s_(options.anytime ? 0.0 : options.goal_slack_s) {
    memory.clear();
    // A goal at rest is reached at rest; a moving one from any lattice velocity near its own (the
    // regenerated last segment makes up the difference), or the search would hunt for one heading.
    const bool moving_goal = std::hypot(goal.velocity_mps[0], goal.velocity_mps[1]) > 1e-9;
    for (int i = 0; i < static_cast<int>(tables_.velocities.size()); ++i) {
      const double dv =
          std::hypot(tables_.velocities[i][0] - goal.velocity_mps[0], tables_.velocities[i][1] - goal.velocity_mps[1]);
      ends_goal_.push_back(i == goal_velocity_ || (moving_goal && dv <= kGoalVelocityTolerance_mps));
    }
  }

  [[nodiscard]] bool connected(double x, double y) const {
    return goal_component_ != 0 && map_.component(x, y) == goal_component_;
  }

  /// Adds a start state reached from the measured start by `segment` (none: the start is this state).
  void add_start(const NodeKey& key, std::optional<CheckedSegment> segment, double cost) {
    if (auto it = nodes_.find(key.packed()); it != nodes_.end() && it->second.g <= cost) return;
    // Queued on the heuristic's promise, as successors are: a start state behind the start (away from
    // the goal) is seldom taken, and the grid search need not settle the cells around it.
    const double promised = promised_h(key);
    if (!std::isfinite(promised)) return;
    const float clearance_m = segment ? static_cast<float>(segment->clearance_m) : HUGE_VALF;
    NodeInfo& node = nodes_[key.packed()];
    node = {cost, clearance_m, key.packed(), -1, key, false, false, -1.0};
    if (segment)
      first_segments_[key.packed()] = segment->segment;
    else
      first_segments_.erase(key.packed());
    queue(key.packed(), node);
  }

  /// The segment's least clearance when it keeps the map's footprint clear of the map.
  [[nodiscard]] std::optional<CheckedSegment> checked(const PlanarSegment& segment) const {
    const CollisionReport check = check_collision(map_.field(), Chain{{segment}, 0.0}, k_, map_.footprint_radius_m());
    if (!check.collision_free) return std::nullopt;
    return CheckedSegment{segment, check.min_clearance_m};
  }

  /// Primitive `id`, regenerated to leave the exact start and end at `key`'s lattice state, when it
  /// keeps the lattice's limits and clears the map.
  [[nodiscard]] std::optional<CheckedSegment> start_segment(const PlanarState& start, const NodeKey& key,
                                                            int id) const {
    const LatticeConfig& lattice = library_.lattice;
    const Regenerated first =
        regenerate_primitive(k_, start, {key.ix * res_, key.iy * res_}, tables_.velocities[key.velocity],
                             lattice.lean_limit_rad, lattice.speed_limit_mps, library_.primitives[id].duration_s);
    if (first.status != SolveStatus::kOk) return std::nullopt;
    return checked(first.segment);
  }

  /// A start state reached from the exact start at rest by primitive `id` regenerated, queued at the
  /// primitive's nominal duration and regenerated only when the search takes it: of the primitives
  /// from rest, the search takes the few that head toward the goal, so the others cost nothing.
  void add_lazy_start(const NodeKey& key, int id, const PlanarState& start) {
    lazy_start_ = start;
    const double nominal = library_.primitives[id].duration_s;
    if (auto it = nodes_.find(key.packed()); it != nodes_.end() && it->second.g <= nominal) return;
    add_start(key, std::nullopt, nominal);
    if (nodes_.count(key.packed())) lazy_starts_[key.packed()] = id;
  }

  [[nodiscard]] const std::vector<std::array<double, 2>>& velocities() const { return tables_.velocities; }
  [[nodiscard]] const std::vector<int>& primitives_from(int velocity) const { return tables_.by_start[velocity]; }
  [[nodiscard]] NodeKey step(const NodeKey& from, int primitive) const {
    return {from.ix + tables_.steps[primitive].ix, from.iy + tables_.steps[primitive].iy,
            tables_.steps[primitive].velocity};
  }
  [[nodiscard]] bool has_starts() const { return !open_.empty(); }
  [[nodiscard]] const Primitive& primitive(int id) const { return library_.primitives[id]; }
  GoalDistance& distance() { return distance_; }
  /// The whole query's deadline passed (the search, or the heuristic's grid search, stopped at it).
  [[nodiscard]] bool expired() const { return distance_.expired() || deadline_.passed(); }

  /// Runs ARA* (or one weighted A*) until the goal is reached and, in anytime mode, the budget is
  /// spent; the best path found, if any. result.status tells why there is none.
  std::optional<LatticePath> run(PlanResult& result) {
    std::optional<LatticePath> best;
    for (;;) {
      const Outcome outcome = improve(result, !best);
      // Out of budget (or stalled) after the goal was offered: that path is kept, not thrown away for
      // the grid's (near a goal at rest, states still moving look cheaper than the goal already
      // found, and the search could flood them until it stalled).
      const bool offered = goal_g_ < DistanceField::unreachable() && (!best || goal_g_ < best->cost);
      if (outcome == Outcome::kSolved || (outcome == Outcome::kBudget && offered)) {
        best = extract();
        result.final_weight = weight_;
        ++result.solutions;
      }
      if (outcome != Outcome::kSolved || !options_.anytime || weight_ <= 1.0) {
        const bool exhausted = outcome == Outcome::kExhausted && !expired();
        if (!best) result.status = exhausted ? PlanStatus::kGoalUnreachable : PlanStatus::kBudgetExhausted;
        return best;
      }
      weight_ = std::max(1.0, weight_ - options_.weight_step);
      reopen();
    }
  }

 private:
  enum class Outcome { kSolved, kExhausted, kBudget };

  [[nodiscard]] bool out_of_budget(long expansions) const {
    if (expansions > termination_.max_expansions || distance_.expired() || search_deadline_.passed()) return true;
    const Termination& end = termination_;
    return expansions % 64 == 0 && end.stop_requested && end.stop_requested();
  }

  /// Lower bound on the time to the goal from a state, s: the coarse footprint grid's distance (an
  /// 8-connected path is at most kOctileExcess longer than the shortest one, less two blocks for the
  /// ends; admissible up to the blocks' discretization; with the clearance cost, heuristic_cost), or
  /// the straight line, over the speed limit. With the cost, the ends' allowance is taken at the plain
  /// rate: near walls h may then exceed the true cost by up to weight x slack_m_ / speed limit (about
  /// 1 s). Taken at the costliest rate instead, h would be a strict bound but a looser one, which
  /// floods more near walls; the search is weighted anyway, so admissibility is not what it buys.
  /// Only for a state of the search: each was found in the goal's component when it was first met,
  /// and is not looked up again.
  [[nodiscard]] double h(const NodeKey& key) {
    return h_along(key, distance_.distance_m(key.ix * res_, key.iy * res_));
  }

  /// h() where the grid search has settled the state's cell already (looked up, nothing settled).
  [[nodiscard]] std::optional<double> settled_h(const NodeKey& key) const {
    const std::optional<double> along = distance_.settled_distance_m(key.ix * res_, key.iy * res_);
    return along ? std::optional<double>(h_along(key, *along)) : std::nullopt;
  }

  /// h() of a state whose grid distance to the goal is along_m.
  [[nodiscard]] double h_along(const NodeKey& key, double along_m) const {
    if (!std::isfinite(along_m)) return along_m;
    const double dx = goal_.position_m[0] - key.ix * res_, dy = goal_.position_m[1] - key.iy * res_;
    const double euclid = std::max(0.0, std::sqrt(dx * dx + dy * dy) - tolerance_m_);
    return std::max(euclid, (along_m - slack_m_) / kOctileExcess) / library_.lattice.speed_limit_mps;
  }

  /// A lower bound on h() that settles no cell of the grid search: h() itself where the grid search
  /// has settled the state's cell, else the straight line over the speed limit. What a state is
  /// queued with until it is taken, when h() is computed only for it.
  [[nodiscard]] double cheap_h(const NodeKey& key) const { return settled_h(key).value_or(straight_line_h(key)); }

  /// cheap_h() of a state in the goal's component; unreachable elsewhere.
  [[nodiscard]] double promised_h(const NodeKey& key) const {
    return connected(key.ix * res_, key.iy * res_) ? cheap_h(key) : DistanceField::unreachable();
  }

  /// The straight line to the goal over the speed limit, wherever the state is.
  [[nodiscard]] double straight_line_h(const NodeKey& key) const {
    const double dx = goal_.position_m[0] - key.ix * res_, dy = goal_.position_m[1] - key.iy * res_;
    return std::max(0.0, std::sqrt(dx * dx + dy * dy) - tolerance_m_) / library_.lattice.speed_limit_mps;
  }

  /// Queues a state of the search at its cost: with h() when known (or settled already), else on its
  /// promise (h() follows when it is taken). Every state queued was found in the goal's component
  /// when it was first met.
  void queue(std::uint64_t key, NodeInfo& node) {
    if (node.h < 0.0) node.h = settled_h(node.key).value_or(-1.0);
    if (node.h >= 0.0) {
      open_.push({node.g + weight_ * node.h, node.g, key, true});
    } else {
      open_.push({node.g + weight_ * straight_line_h(node.key), node.g, key, false});
    }
  }

  /// The state as a segment end: the lattice position and velocity, upright.
  [[nodiscard]] PlanarState state_of(const NodeKey& key) const {
    const std::array<double, 2>& v = tables_.velocities[key.velocity];
    return {AxisState{key.ix * res_, v[0], 0, 0, 0}, AxisState{key.iy * res_, v[1], 0, 0, 0}};
  }

  /// Offers the goal reached from a state by `segment` (none: the state is the goal) at total cost.
  void offer_goal(const NodeKey& key, std::optional<CheckedSegment> segment, double total) {
    if (total >= goal_g_) return;
    goal_g_ = total;
    goal_node_ = key.packed();
    goal_clearance_m_ = segment ? segment->clearance_m : HUGE_VAL;
    goal_segment_.reset();
    if (segment) goal_segment_ = segment->segment;
    open_.push({goal_g_, goal_g_, kGoalKey});
  }

  /// The goal from a state being expanded: from a state at the goal's velocity near it, one
  /// regenerated segment; and from a moving state whose primitive would end at the goal's velocity
  /// near it, that primitive regenerated to end at the exact goal instead (no stop at a nearby cell).
  void consider_goal(const NodeKey& key, double g) {
    const PlanarState from = state_of(key);
    const double distance = std::hypot(goal_.position_m[0] - from.x.x_m, goal_.position_m[1] - from.y.x_m);
    const LatticeConfig& lattice = library_.lattice;
    if (ends_goal_[key.velocity] && distance <= tolerance_m_ + 1e-9) {
      const double dv = std::hypot(goal_.velocity_mps[0] - from.x.v_mps, goal_.velocity_mps[1] - from.y.v_mps);
      if (distance < 1e-9 && dv < 1e-12) return offer_goal(key, std::nullopt, g);
      const Regenerated last =
          shortest_primitive(k_, from, goal_.position_m, goal_.velocity_mps, lattice.lean_limit_rad,
                             lattice.speed_limit_mps, std::max(1.0, 2.0 * distance / lattice.speed_limit_mps));
      if (last.status == SolveStatus::kOk) {
        if (const std::optional<CheckedSegment> clear = checked(last.segment))
          offer_goal(key, clear, g + last.segment.duration_s());
      }
    }
    if (distance > tables_.reach_m + tolerance_m_) return;
    for (int id : tables_.by_start[key.velocity]) {
      const NodeKey end = step(key, id);
      if (!ends_goal_[end.velocity] || end.velocity == key.velocity) continue;
      if (std::hypot(goal_.position_m[0] - end.ix * res_, goal_.position_m[1] - end.iy * res_) > tolerance_m_ + 1e-9)
        continue;
      const Primitive& p = library_.primitives[id];
      if (g + p.cost >= goal_g_) continue;
      const Regenerated last = regenerate_primitive(k_, from, goal_.position_m, goal_.velocity_mps,
                                                    lattice.lean_limit_rad, lattice.speed_limit_mps, p.duration_s);
      if (last.status != SolveStatus::kOk) continue;
      if (const std::optional<CheckedSegment> clear = checked(last.segment))
        offer_goal(key, clear, g + last.segment.duration_s());
    }
  }

  Outcome improve(PlanResult& result, bool may_stall) {
    long since_progress = 0;
    while (!open_.empty()) {
      const OpenEntry top = open_.top();
      open_.pop();
      if (top.key == kGoalKey) {
        if (top.g == goal_g_) return Outcome::kSolved;
        continue;
      }
      if (top.f + goal_slack_s_ >= goal_g_) {  // nothing left improves on the goal enough
        open_.push(top);                       // still open for ARA*'s next weight
        return Outcome::kSolved;
      }
      if (top.primitive >= 0) {  // an edge taken on its promise: checked now, and queued at its true cost
        take_edge(top);
        continue;
      }
      NodeInfo& node = nodes_[top.key];
      if (node.closed || top.g > node.g || !std::isfinite(node.g)) continue;
      if (connect_lazy_start(node)) continue;  // queued again at its true cost (or not a start after all)
      if (!top.exact_h) {                      // taken on the heuristic's promise: queue it again with h()
        if (node.h < 0.0) node.h = h(node.key);
        if (!std::isfinite(node.h)) {
          node.closed = true;  // cannot reach the goal
          continue;
        }
        open_.push({top.g + weight_ * node.h, top.g, top.key, true});
        continue;
      }
      node.closed = true;
      ++result.expansions;
      if (out_of_budget(result.expansions)) return Outcome::kBudget;
      if (result.expansions == options_.flood_expansions) raise_weight_if_flooding();
      // Flooding: many expansions and no state nearer the goal (the grid path goes where the primitives cannot).
      const double to_go = weight_ > 0.0 ? (top.f - top.g) / weight_ : 0.0;
      if (to_go < best_to_go_ - kProgress_s) {
        best_to_go_ = to_go, since_progress = 0;
      } else if (may_stall && options_.grid_fallback && ++since_progress > options_.stall_expansions) {
        return Outcome::kBudget;
      }
      if (options_.record_reach) result.reach_m.push_back({float(node.key.ix * res_), float(node.key.iy * res_)});
      consider_goal(node.key, node.g);
      expand(node.key, node.g, node.clearance_m);
    }
    if (goal_g_ < DistanceField::unreachable()) return Outcome::kSolved;
    // No primitive left from rest (lazy starts hold no first segment until one connects).
    if (lazy_start_ && first_segments_.empty() && !nearby_starts_tried_) {
      add_nearby_starts(*lazy_start_);
      if (!open_.empty()) return improve(result, may_stall);
    }
    return Outcome::kExhausted;
  }

  /// Weighted A* still short of the goal after options_.flood_expansions expansions goes on greedier, at
  /// options_.flood_weight (ARA* keeps its own schedule).
  void raise_weight_if_flooding() {
    if (options_.anytime || goal_g_ < DistanceField::unreachable() || options_.flood_weight <= weight_) return;
    open_.reweight(options_.flood_weight / weight_);
    weight_ = options_.flood_weight;
  }

  /// Connects a lazy start state now (true when it was one and still reached from the start). Done
  /// before an expansion compares its offer with the state's cost too: the nominal cost is not the
  /// true one, and an offer dropped against it would be lost for good.
  bool connect_lazy_start(NodeInfo& node) {
    const auto lazy = lazy_starts_.find(node.key.packed());
    if (lazy == lazy_starts_.end()) return false;
    const int id = lazy->second;
    lazy_starts_.erase(lazy);
    if (node.primitive >= 0) return false;  // an expansion has reached it since
    verify_lazy_start(node, id);
    return true;
  }

  void verify_lazy_start(NodeInfo& node, int id) {
    const std::optional<CheckedSegment> first = start_segment(*lazy_start_, node.key, id);
    if (!first) {
      node.g = DistanceField::unreachable();  // not from here; an expansion may still reach the state
      return;
    }
    node.g = first->segment.duration_s();
    node.clearance_m = static_cast<float>(first->clearance_m);
    first_segments_[node.key.packed()] = first->segment;
    queue(node.key.packed(), node);
  }

 public:
  /// Start states at the 3 x 3 lattice cells around a point ahead of the start (at its own lattice
  /// velocity and at rest), each reached by the shortest regenerated segment: where no primitive
  /// leaves from the start.
  void add_nearby_starts(const PlanarState& start) {
    nearby_starts_tried_ = true;
    const LatticeConfig& lattice = library_.lattice;
    const bool at_rest = std::hypot(start.x.v_mps, start.y.v_mps) < 0.05;
    const int velocity = at_rest ? 0 : velocity_index(tables_.velocities, {start.x.v_mps, start.y.v_mps});
    const double lead_s = at_rest ? 0.0 : 0.5;
    const long lx = std::lround((start.x.x_m + start.x.v_mps * lead_s) / res_),
               ly = std::lround((start.y.x_m + start.y.v_mps * lead_s) / res_);
    std::vector<int> velocity_choices{velocity};
    if (velocity != 0) velocity_choices.push_back(0);
    for (int v : velocity_choices) {
      for (long dy = -1; dy <= 1; ++dy) {
        for (long dx = -1; dx <= 1; ++dx) {
          const NodeKey key{lx + dx, ly + dy, v};
          const std::array<double, 2> p{key.ix * res_, key.iy * res_};
          if (!connected(p[0], p[1])) continue;
          const double distance = std::hypot(p[0] - start.x.x_m, p[1] - start.y.x_m);
          const Regenerated first =
              shortest_primitive(k_, start, p, tables_.velocities[v], lattice.lean_limit_rad, lattice.speed_limit_mps,
                                 std::max(0.5, 2.0 * distance / lattice.speed_limit_mps));
          if (first.status != SolveStatus::kOk) continue;
          if (const std::optional<CheckedSegment> clear = checked(first.segment))
            add_start(key, clear, first.segment.duration_s());
        }
      }
    }
  }

 private:
  /// The successors of a state. Weighted A* queues each edge unchecked, at the cost it has if it keeps
  /// the margin, and checks it only when it is taken (lazy weighted A*, Cohen et al. 2014): most
  /// edges are never taken, and their checks were most of a search's time. A state not met yet is
  /// looked up in the goal's component then too. ARA* checks every edge as it is generated (its
  /// INCONS bookkeeping wants each state's true cost at once).
  void expand(const NodeKey key, const double g0, const float clearance_m) {
    for (int id : tables_.by_start[key.velocity]) {
      const Primitive& p = library_.primitives[id];
      const NodeKey next = step(key, id);
      auto it = nodes_.find(next.packed());
      // Weighted A* leaves closed states be; ARA* remembers their improvements for the next weight.
      if (it != nodes_.end() && it->second.closed && !options_.anytime) continue;
      if (it != nodes_.end()) connect_lazy_start(it->second);
      // The cheapest it could cost; skip the check when that cannot improve the state.
      const double least_g = g0 + p.cost + options_.objective.smoothness_weight * tables_.velocity_change_s[id];
      if (it != nodes_.end() && least_g >= it->second.g) continue;
      const bool known = it != nodes_.end() && it->second.h >= 0.0;
      if (!options_.anytime) {  // a state not met yet is looked up in the goal's component when taken
        const double to_go = known ? it->second.h : cheap_h(next);
        open_.push({least_g + weight_ * to_go, least_g, next.packed(), known, id, key.packed()});
        continue;
      }
      // A state met before was found in the goal's component then.
      if (it == nodes_.end() && !std::isfinite(promised_h(next))) continue;
      const std::optional<EdgeCost> edge = edge_cost(key, id, g0, clearance_m);
      if (!edge || (it != nodes_.end() && edge->g >= it->second.g)) continue;
      improve_state(next, *edge, key.packed(), id);
    }
  }

  /// An unchecked edge taken from the open list: checked, and its state improved at its true cost.
  void take_edge(const OpenEntry& edge) {
    const auto it = nodes_.find(edge.key);
    if (it != nodes_.end()) connect_lazy_start(it->second);
    if (it != nodes_.end() && (it->second.closed || edge.g >= it->second.g)) return;
    const NodeInfo& parent = nodes_.at(edge.parent);
    const NodeKey next = step(parent.key, edge.primitive);
    if (it == nodes_.end() && !connected(next.ix * res_, next.iy * res_)) {
      close_for_good(next);  // first met: outside the goal's component, so no edge to it is taken again
      return;
    }
    const std::optional<EdgeCost> cost = edge_cost(parent.key, edge.primitive, parent.g, parent.clearance_m);
    if (!cost || (it != nodes_.end() && cost->g >= it->second.g)) return;
    improve_state(next, *cost, edge.parent, edge.primitive);
  }

  /// A state that cannot reach the goal, as weighted A* leaves a closed state be.
  void close_for_good(const NodeKey& key) {
    NodeInfo& n = nodes_[key.packed()];
    n.key = key, n.g = DistanceField::unreachable(), n.closed = true;
  }

  /// A state's cost through an edge, and the least clearance of its path through it.
  struct EdgeCost {
    double g;
    float clearance_m;
  };

  /// The state's cost through primitive `id` from `from` (at cost g0, its path's least clearance
  /// clearance_m): time, plus up to as much again where the clearance is below the margin (keep off
  /// walls where there is room), plus the smoothness cost. None where the primitive touches the map
  /// or, at speed, leaves less room than its braking distance (a push at speed needs room to stop).
  [[nodiscard]] std::optional<EdgeCost> edge_cost(const NodeKey& from, int id, double g0, float clearance_m) const {
    const CollisionReport check =
        check_collision(map_.field(), tables_.prepared[id], from.ix * res_, from.iy * res_, map_.footprint_radius_m());
    if (!check.collision_free) return std::nullopt;
    const double braking_m =
        options_.objective.braking_decel_mps2 > 0.0
            ? tables_.speeds[id] * tables_.speeds[id] / (2.0 * options_.objective.braking_decel_mps2)
            : 0.0;
    if (check.min_clearance_m < braking_m) return std::nullopt;
    const double margin = options_.objective.clearance_margin_m;
    const double penalty = margin > 0.0 ? std::max(0.0, (margin - check.min_clearance_m) / margin) : 0.0;
    const double smoothness_s = options_.objective.smoothness_weight * tables_.velocity_change_s[id];
    return EdgeCost{
        g0 + library_.primitives[id].cost * (1.0 + options_.objective.clearance_weight * penalty) + smoothness_s,
        std::min(clearance_m, static_cast<float>(check.min_clearance_m))};
  }

  /// Records the state's better cost and path, and queues it (ARA*: a state closed already waits in
  /// INCONS for the next weight).
  void improve_state(const NodeKey& next, const EdgeCost& cost, std::uint64_t parent, int id) {
    NodeInfo& n = nodes_[next.packed()];
    const bool was_closed = n.closed;
    n.g = cost.g, n.parent = parent, n.primitive = id, n.key = next;
    n.clearance_m = cost.clearance_m;
    if (was_closed) {
      if (!n.inconsistent) n.inconsistent = true, inconsistent_.push_back(next.packed());
    } else {
      queue(next.packed(), n);
    }
  }

  /// ARA*'s move to the next weight: OPEN := OPEN + INCONS with the new weight, CLOSED := empty.
  void reopen() {
    std::vector<std::uint64_t> keys = std::move(inconsistent_);
    inconsistent_.clear();
    for (; !open_.empty(); open_.pop()) {
      if (open_.top().key != kGoalKey && !nodes_.at(open_.top().key).closed) keys.push_back(open_.top().key);
    }
    nodes_.for_each([](NodeInfo& n) { n.closed = n.inconsistent = false; });
    std::sort(keys.begin(), keys.end());
    keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
    for (std::uint64_t key : keys) {
      NodeInfo& n = nodes_.at(key);
      if (n.h < 0.0) n.h = h(n.key);
      open_.push({n.g + weight_ * n.h, n.g, key});
    }
    open_.push({goal_g_, goal_g_, kGoalKey});
  }

  LatticePath extract() {
    LatticePath path;
    path.cost = goal_g_;
    path.clearance_m = std::min(goal_clearance_m_, static_cast<double>(nodes_.at(goal_node_).clearance_m));
    for (std::uint64_t key = goal_node_;;) {
      const NodeInfo& n = nodes_.at(key);
      path.nodes.push_back(n.key);
      if (n.primitive < 0) break;
      path.primitives.push_back(n.primitive);
      key = n.parent;
    }
    std::reverse(path.nodes.begin(), path.nodes.end());
    std::reverse(path.primitives.begin(), path.primitives.end());
    if (auto it = first_segments_.find(path.nodes.front().packed()); it != first_segments_.end())
      path.first = it->second;
    path.last = goal_segment_;
    return path;
  }

  const FlatConstants& k_;
  const PlanningMap& map_;
  const PrimitiveLibrary& library_;
  const LibraryTables& tables_;
  const PlanGoal goal_;
  const PlannerOptions& options_;
  const Termination& termination_;
  const Deadline deadline_;
  const Deadline search_deadline_;
  const double res_;
  const double tolerance_m_;
  const double slack_m_;  // what the grid distance may exceed the true one by at the ends
  GoalDistance& distance_;
  const int goal_component_;
  const int goal_velocity_;
  std::vector<bool> ends_goal_;  // per lattice velocity: may a state at it end the search
  NodeTable& nodes_;
  std::unordered_map<std::uint64_t, PlanarSegment>& first_segments_;
  std::unordered_map<std::uint64_t, int>& lazy_starts_;  // start states still to connect: their primitive
  std::optional<PlanarState> lazy_start_;                // the exact start they leave from (at rest)
  bool nearby_starts_tried_ = false;
  OpenList& open_;
  std::vector<std::uint64_t>& inconsistent_;
  double weight_;  // the current heuristic weight; ARA* lowers it
  double goal_g_ = DistanceField::unreachable();
  const double goal_slack_s_;  // PlannerOptions::goal_slack_s; none for ARA*, which spends its budget improving
  std::uint64_t goal_node_ = 0;
  std::optional<PlanarSegment> goal_segment_;
  double goal_clearance_m_ = HUGE_VAL;  // of goal_segment_
  double best_to_go_ = DistanceField::unreachable();
};

/// The lattice states a measured start connects to. Straight into the lattice: every primitive from
/// the start's nearest lattice velocity, applied at its nearest lattice cell, regenerated to begin at
/// the exact start state (no hop to a neighbouring cell, no stop). Only when none of those is clear,
/// the states around where its motion leads in half a second, at that velocity and at rest.
void add_start_states(const LatticeConfig& lattice, const PlanarState& start, LatticeSearch& search) {
  const double res = lattice.resolution_m;
  const bool at_rest = std::hypot(start.x.v_mps, start.y.v_mps) < 0.05;
  const long cx = std::lround(start.x.x_m / res), cy = std::lround(start.y.x_m / res);
  const bool on_lattice = at_rest && std::hypot(start.x.x_m - cx * res, start.y.x_m - cy * res) < 1e-6 &&
                          std::hypot(start.x.v_mps, start.y.v_mps) < 1e-9 &&
                          std::abs(start.x.lean_rad) + std::abs(start.y.lean_rad) < 1e-12 &&
                          std::abs(start.x.lean_rate_radps) + std::abs(start.y.lean_rate_radps) < 1e-12;
  if (on_lattice) {
    search.add_start({cx, cy, 0}, std::nullopt, 0.0);
    return;
  }
  const int velocity = at_rest ? 0 : velocity_index(search.velocities(), {start.x.v_mps, start.y.v_mps});
  for (int id : search.primitives_from(velocity)) {
    const NodeKey key = search.step({cx, cy, velocity}, id);
    // From rest, into motion: a step to another rest state is the hop this connection avoids.
    if (velocity == 0 && key.velocity == 0) continue;
    if (search.expired()) return;
    if (!search.connected(key.ix * res, key.iy * res)) continue;
    if (at_rest) {
      search.add_lazy_start(key, id, start);
      continue;
    }
    if (const std::optional<CheckedSegment> first = search.start_segment(start, key, id)) {
      search.add_start(key, first, first->segment.duration_s());
    }
  }
  if (!search.has_starts()) search.add_nearby_starts(start);
}

/// The path as one chain of segments: the regenerated ends around the translated primitives.
Chain primitive_chain(const FlatConstants& k, const PrimitiveLibrary& library, const LatticePath& path) {
  const double res = library.lattice.resolution_m;
  Chain chain;
  if (path.first) chain.segments.push_back(*path.first);
  for (std::size_t i = 0; i < path.primitives.size(); ++i) {
    chain.segments.push_back(
        translated(k, library.primitives[path.primitives[i]].segment, path.nodes[i].ix * res, path.nodes[i].iy * res));
  }
  if (path.last) chain.segments.push_back(*path.last);
  if (chain.segments.empty()) chain.segments.push_back(PlanarSegment{});  // the start is the goal: stay
  return chain;
}

/// The segment that stays at a position at rest, upright.
PlanarSegment hold(const FlatConstants& k, const std::array<double, 2>& p) {
  PlanarSegment s;
  s.x.coefficients[0] = k.lambda1 / k.radius_m * p[0];
  s.y.coefficients[0] = k.lambda1 / k.radius_m * p[1];
  s.x.duration_s = s.y.duration_s = kHold_s;
  return s;
}

}  // namespace

struct LatticePlanner::Impl {
  Impl(const FlatConstants& k, const PlanningMap& map, const PrimitiveLibrary& library, detail::Pages pages,
       const PlannerOptions* typical, LibraryTablesPtr shared)
      : k(k),
        map(map),
        library(library),
        shared_tables(shared ? std::move(shared) : build_library_tables(k, library)),
        tables(*shared_tables),
        memory(pages == detail::Pages::kLazy ? NodeTable::kOneQuerySlots : NodeTable::kPlannerSlots),
        heuristic(map.coarse_footprint(), pages),
        from_start(map.footprint(), pages) {
    if (typical) heuristic.prefill_step_factors(heuristic_cost(map, *typical));
    memory.open.reserve(pages == detail::Pages::kLazy ? NodeTable::kOneQuerySlots : std::size_t{1} << 16);
  }
  PlanResult plan(const PlanningProblem& problem, const PlannerOptions& options);
  /// The plan from a start within the limits, its budget counted from `begin`.
  PlanResult plan_from(const PlanarState& start, const PlanGoal& goal, const PlannerOptions& options,
                       const Termination& termination, Clock::time_point begin);
  /// The heuristic's goal distance for this query: the last one's when it searched this goal with
  /// this cost (under the new deadline), else a new search.
  GoalDistance& heuristic_for(const PlanGoal& goal, const std::array<double, 2>& start_m, const PlannerOptions& options,
                              const Deadline& deadline) {
    const ClearanceCost cost = heuristic_cost(map, options);
    if (heuristic.searches(goal.position_m, cost)) {
      heuristic.set_deadline(deadline);
    } else {
      heuristic.restart(goal.position_m, start_m, nullptr, cost, deadline);
    }
    return heuristic;
  }

  const FlatConstants k;
  const PlanningMap& map;
  const PrimitiveLibrary& library;
  const LibraryTablesPtr shared_tables;
  const LibraryTables& tables;
  SearchMemory memory;
  GoalDistance heuristic;   // on the coarse footprint grid, to the last query's goal
  GoalDistance from_start;  // the grid path's search, on the footprint grid
};

LatticePlanner::LatticePlanner(const FlatConstants& k, const PlanningMap& map, const PrimitiveLibrary& library,
                               const PlannerOptions& typical, LibraryTablesPtr tables)
    : impl_(std::make_unique<Impl>(k, map, library, detail::Pages::kPrefaulted, &typical, std::move(tables))) {}
LatticePlanner::LatticePlanner(const FlatConstants& k, const PlanningMap& map, const PrimitiveLibrary& library,
                               OneQuery)
    : impl_(std::make_unique<Impl>(k, map, library, detail::Pages::kLazy, nullptr, nullptr)) {}
LatticePlanner::~LatticePlanner() = default;
LatticePlanner::LatticePlanner(LatticePlanner&&) noexcept = default;
LatticePlanner& LatticePlanner::operator=(LatticePlanner&&) noexcept = default;

const PlanningMap& LatticePlanner::map() const { return impl_->map; }
const PrimitiveLibrary& LatticePlanner::library() const { return impl_->library; }

PlanResult LatticePlanner::plan(const PlanningProblem& problem, const PlannerOptions& options) {
  return impl_->plan(problem, options);
}

PlanResult plan_on_lattice(const FlatConstants& k, const PlanningMap& map, const PrimitiveLibrary& library,
                           const PlanningProblem& problem, const PlannerOptions& options) {
  return LatticePlanner(k, map, library, LatticePlanner::OneQuery{}).plan(problem, options);
}

PlanResult LatticePlanner::Impl::plan(const PlanningProblem& problem, const PlannerOptions& options) {
  const auto begin = Clock::now();
  const auto none = [&](PlanStatus status) {
    PlanResult result;
    result.status = status;
    result.limits = library.limits();
    result.planning_time_ms = elapsed_ms(begin);
    return result;
  };
  if (!problem.validate().valid()) return none(PlanStatus::kInvalidProblem);
  // The plan keeps the library's lattice limits: they must lie within the problem's.
  const ChainLimits& lattice = library.limits();
  if (problem.limits && (lattice.lean_limit_rad > problem.limits->normal.lean_limit_rad * (1.0 + 1e-12) ||
                         (problem.limits->normal.limits_speed() &&
                          lattice.speed_limit_mps > problem.limits->normal.speed_limit_mps * (1.0 + 1e-12))))
    return none(PlanStatus::kInvalidProblem);
  const PlanarState& start = problem.start;
  const bool can_brake = problem.limits && problem.limits->emergency_plan_lean_rad() > library.limits().lean_limit_rad;
  if (!can_brake || within_limits(start, library.limits()))
    return plan_from(start, problem.goal, options, problem.termination, begin);
  // Past the limits (a hard push): brake back within them first, then plan from there.
  Limits braking = *problem.limits;
  braking.normal = library.limits();
  const std::optional<BrakingPrefix> prefix = brake_into_limits(k, map, start, braking);
  if (!prefix) return none(PlanStatus::kStartPastLimits);
  return after_braking(k, *prefix, plan_from(prefix->end, problem.goal, options, problem.termination, begin));
}

PlanResult LatticePlanner::Impl::plan_from(const PlanarState& start, const PlanGoal& goal,
                                           const PlannerOptions& options, const Termination& termination,
                                           Clock::time_point begin) {
  PlanResult result;
  result.limits = library.limits();
  const ClearanceField& field = map.field();
  const double radius = map.footprint_radius_m();
  const auto finish = [&](PlanStatus status) {
    result.status = status;
    result.planning_time_ms = elapsed_ms(begin);
    return result;
  };
  if (!field.footprint_free(start.x.x_m, start.y.x_m, radius)) return finish(PlanStatus::kStartInCollision);
  if (!field.footprint_free(goal.position_m[0], goal.position_m[1], radius))
    return finish(PlanStatus::kGoalInCollision);
  const std::array<double, 2> start_m{start.x.x_m, start.y.x_m};
  const bool still = std::abs(start.x.v_mps) + std::abs(start.y.v_mps) + std::abs(start.x.lean_rad) +
                         std::abs(start.y.lean_rad) + std::abs(start.x.lean_rate_radps) +
                         std::abs(start.y.lean_rate_radps) + std::abs(start.x.lean_accel_radps2) +
                         std::abs(start.y.lean_accel_radps2) <
                     1e-12;
  if (still && std::hypot(goal.position_m[0] - start_m[0], goal.position_m[1] - start_m[1]) < 1e-9 &&
      std::hypot(goal.velocity_mps[0], goal.velocity_mps[1]) < 1e-12) {
    result.chain.segments.push_back(hold(k, start_m));
    result.min_clearance_m = field.clearance_m(start_m[0], start_m[1], radius + 1.0) - radius;
    result.smoothed = true;
    return finish(PlanStatus::kOk);
  }
  const LatticeConfig& lattice = library.lattice;
  // The budget is a deadline for the whole query; the lattice search has its share of it (in anytime
  // mode, what the smoothing of its best plan leaves; without a grid path to fall back on, all of it).
  const double budget_ms = termination.time_budget_ms;
  const Deadline deadline = Deadline::after_ms(budget_ms, begin);
  const double search_share = options.anytime         ? options.anytime_search_share
                              : options.grid_fallback ? options.lattice_budget_share
                                                      : 1.0;
  const Deadline search_deadline = Deadline::after_ms(search_share * budget_ms, begin);
  if (deadline.passed()) return finish(PlanStatus::kBudgetExhausted);
  LatticeSearch search(k, map, library, tables, memory, heuristic_for(goal, start_m, options, deadline), goal, options,
                       termination, deadline, search_deadline);
  if (!search.connected(start_m[0], start_m[1])) return finish(PlanStatus::kGoalUnreachable);
  add_start_states(lattice, start, search);
  const std::optional<LatticePath> path = search.run(result);
  if (path) {
    const double res = lattice.resolution_m;
    for (const NodeKey& n : path->nodes) result.keyframes_m.push_back({n.ix * res, n.iy * res});
    TrajectoryBuildRequest request;
    request.start = start;
    request.goal_m = goal.position_m, request.goal_velocity_mps = goal.velocity_mps;
    request.limits = result.limits;
    request.fallback = primitive_chain(k, library, *path);
    request.fallback_clearance_m = path->clearance_m;
    request.smooth = options.smooth && path->nodes.size() >= 2;
    request.deadline = deadline;
    request.braking_decel_mps2 = options.objective.braking_decel_mps2;
    request.timing_tolerance = options.timing_tolerance;
    request.timing_method = options.timing_method;
    request.keyframe_spacing_m = options.keyframe_spacing_m;
    request.ramp_keyframes = options.ramp_keyframes;
    request.pull_waypoints = options.pull_waypoints;
    // Interior keyframes: the lattice states (the first one only when a segment leads to it), the
    // last one only when a segment leads on from it to the exact goal.
    const std::size_t end = path->last ? path->nodes.size() : path->nodes.size() - 1;
    for (std::size_t i = path->first ? 0 : 1; i < end; ++i) {
      request.waypoints.push_back({result.keyframes_m[i], search.velocities()[path->nodes[i].velocity]});
    }
    const TrajectoryBuild built = build_trajectory(k, map, request);
    if (built.status == PlanStatus::kOk) {
      result.source = KeyframeSource::kLattice;
      result.chain = built.chain;
      result.min_clearance_m = built.min_clearance_m;
      result.smoothed = built.smoothed;
      return finish(PlanStatus::kOk);
    }
    result.status = PlanStatus::kSmoothingFailed;
  }
  // Start and goal share a component of the footprint grid, so the grid has a path even where the
  // lattice found none (exhausted, out of its budget share, stalled, or its chain not clear).
  if (!options.grid_fallback || deadline.passed())
    return finish(deadline.passed() ? PlanStatus::kBudgetExhausted : result.status);
  // The lattice could not thread the passage in its share of the budget: keyframes from the grid path.
  const PlanStatus lattice_status = result.status;
  const TrajectoryBuild built =
      build_from_grid(k, map, start, goal, search.distance(), from_start, options, deadline, result);
  if (built.status == PlanStatus::kBudgetExhausted || deadline.passed()) return finish(PlanStatus::kBudgetExhausted);
  if (built.status != PlanStatus::kOk) return finish(lattice_status);
  result.source = KeyframeSource::kGrid;
  result.chain = built.chain;
  result.min_clearance_m = built.min_clearance_m;
  result.smoothed = built.smoothed;
  return finish(PlanStatus::kOk);
}

}  // namespace flatnav
