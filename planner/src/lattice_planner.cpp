#include "flatnav/planner/lattice_planner.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <queue>
#include <unordered_map>

#include "flatnav/maps/collision.hpp"
#include "flatnav/maps/distance_field.hpp"
#include "flatnav/planner/trajectory_builder.hpp"

namespace flatnav {
namespace {

constexpr double kGoalVelocityTolerance_mps = 0.35;
constexpr double kMovingGoalLead_s = 1.0;  // a moving goal may be met from where it was this long before
constexpr std::uint64_t kGoalKey = ~std::uint64_t{0};  // the virtual goal every goal state connects to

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
  std::uint64_t parent = 0;
  int primitive = -1;  // from the parent; -1 at a start state
  NodeKey key{};
  bool closed = false;
  bool inconsistent = false;  // improved after it was closed (ARA*'s INCONS list)
};

struct OpenEntry {
  double f, g;
  std::uint64_t key;
  bool operator<(const OpenEntry& o) const { return f > o.f; }  // min-heap
};

/// The segment translated so that it starts at (x0, y0): S gains lambda1 / r times the offset.
PlanarSegment translated(const FlatConstants& k, const PlanarSegment& s, double x0, double y0) {
  PlanarSegment out = s;
  out.x.coefficients[0] += k.lambda1 / k.radius_m * x0;
  out.y.coefficients[0] += k.lambda1 / k.radius_m * y0;
  return out;
}

/// Grid distance from the goal over the map's optimistic coarse grid: never longer than the true
/// path, less the slack of the two cell-centre offsets.
struct CoarseHeuristic {
  const OccupancyGrid& coarse;
  DistanceField distance;
  double slack_m;

  CoarseHeuristic(const PlanningMap& map, const std::array<double, 2>& goal_m, double tolerance_m)
      : coarse(map.coarse()),
        distance(grid_distance_field(map.coarse(), map.coarse_passable(), map.coarse().cell_of(goal_m[0], goal_m[1]))),
        slack_m(2.0 * M_SQRT2 * map.coarse().resolution_m + tolerance_m) {}

  /// Lower bound on the path length from a point to the goal, m (infinity: unreachable).
  [[nodiscard]] double lower_bound_m(double x, double y) const {
    const CellIndex c = coarse.cell_of(x, y);
    if (!coarse.contains(c.ix, c.iy)) return DistanceField::unreachable();
    return std::max(0.0, distance.at(c.ix, c.iy) - slack_m);
  }
};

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

const char* to_string(PlanStatus status) {
  switch (status) {
    case PlanStatus::kOk: return "ok";
    case PlanStatus::kStartInCollision: return "the start is in collision";
    case PlanStatus::kGoalInCollision: return "the goal is in collision";
    case PlanStatus::kGoalUnreachable: return "the goal is unreachable";
    case PlanStatus::kBudgetExhausted: return "the planning budget is exhausted";
    case PlanStatus::kSmoothingFailed: return "no collision-free trajectory could be built";
  }
  return "unknown";
}

const char* to_string(KeyframeSource source) {
  switch (source) {
    case KeyframeSource::kLattice: return "lattice";
    case KeyframeSource::kGrid: return "grid";
    case KeyframeSource::kOmpl: return "ompl";
  }
  return "unknown";
}

PlanningMap::PlanningMap(const ClearanceField& field, double footprint_radius_m, double coarse_cell_m)
    : field_(&field), radius_m_(footprint_radius_m) {
  // A position a valid primitive visits has clearance bound > radius, so its cell's centre distance
  // is > radius, and a continuous path stays inside one 8-connected component of such cells.
  const int w = field.width(), h = field.height();
  labels_.assign(std::size_t(w) * h, 0);
  auto open = [&](int x, int y) { return x >= 0 && y >= 0 && x < w && y < h && field.cell_distance_m(x, y) > radius_m_; };
  std::vector<int> queue;
  int label = 0;
  for (int start = 0; start < w * h; ++start) {
    if (labels_[start] || !open(start % w, start / w)) continue;
    labels_[start] = ++label;
    queue.assign(1, start);
    for (std::size_t head = 0; head < queue.size(); ++head) {
      const int x = queue[head] % w, y = queue[head] / w;
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          const std::size_t next = std::size_t(y + dy) * w + x + dx;
          if (open(x + dx, y + dy) && !labels_[next]) labels_[next] = label, queue.push_back(static_cast<int>(next));
        }
      }
    }
  }
  // Coarse grid, optimistic: a coarse cell is open if any fine cell in it is, dilated by one cell so
  // the no-corner-cutting rule of the grid search cannot block what the fine grid allows.
  const int block = std::max(1, static_cast<int>(std::round(coarse_cell_m / field.resolution_m())));
  coarse_.resolution_m = block * field.resolution_m();
  coarse_.origin_x_m = field.origin_x_m();
  coarse_.origin_y_m = field.origin_y_m();
  coarse_.width = (w + block - 1) / block;
  coarse_.height = (h + block - 1) / block;
  coarse_.cells.assign(std::size_t(coarse_.width) * coarse_.height, Cell::kOccupied);
  for (int iy = 0; iy < h; ++iy) {
    for (int ix = 0; ix < w; ++ix) {
      if (labels_[std::size_t(iy) * w + ix]) coarse_.at(ix / block, iy / block) = Cell::kFree;
    }
  }
  const std::vector<std::uint8_t> passable = passable_cells(coarse_);
  coarse_passable_ = passable;
  for (int iy = 0; iy < coarse_.height; ++iy) {
    for (int ix = 0; ix < coarse_.width; ++ix) {
      if (!passable[std::size_t(iy) * coarse_.width + ix]) continue;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx)
          if (coarse_.contains(ix + dx, iy + dy)) coarse_passable_[std::size_t(iy + dy) * coarse_.width + ix + dx] = 1;
    }
  }
}

int PlanningMap::component(double x_m, double y_m) const {
  const ClearanceField& f = *field_;
  const int ix = static_cast<int>(std::floor((x_m - f.origin_x_m()) / f.resolution_m()));
  const int iy = static_cast<int>(std::floor((y_m - f.origin_y_m()) / f.resolution_m()));
  if (ix < 0 || iy < 0 || ix >= f.width() || iy >= f.height()) return 0;
  return labels_[std::size_t(iy) * f.width() + ix];
}

PlanResult plan_on_lattice(const FlatConstants& k, const RobotModel& robot, const ClearanceField& field,
                           const PrimitiveLibrary& library, const AxisState& start_x, const AxisState& start_y,
                           const std::array<double, 2>& goal_m, const PlannerOptions& options) {
  const auto begin = Clock::now();
  const PlanningMap map(field, robot.footprint_radius_m, options.coarse_cell_m);
  PlanResult result = plan_on_lattice(k, map, library, start_x, start_y, goal_m, options);
  result.planning_time_ms = std::chrono::duration<double, std::milli>(Clock::now() - begin).count();
  return result;
}

namespace {

/// How close a lattice state must be to end the search: a moving goal is met from farther, about
/// where its own velocity was a second before.
double goal_tolerance(const PlanGoal& goal, const PlannerOptions& options) {
  return std::max(options.goal_tolerance_m, std::hypot(goal.velocity_mps[0], goal.velocity_mps[1]) * kMovingGoalLead_s);
}

/// A lattice path: the start state's connecting segment (if any), the primitives, the goal connection.
struct LatticePath {
  std::vector<NodeKey> nodes;
  std::vector<int> primitives;  // primitives[i] leads from nodes[i] to nodes[i + 1]
  std::optional<PlanarSegment> first, last;
  double cost = 0.0;
};

/// Weighted A* over (lattice cell, velocity), and ARA* when asked: on each improvement the weight
/// drops, the states improved after closing (INCONS) rejoin the open list, and the search goes on
/// from where it was instead of starting over.
class LatticeSearch {
 public:
  LatticeSearch(const FlatConstants& k, const PlanningMap& map, const PrimitiveLibrary& library, const PlanGoal& goal,
                const PlannerOptions& options, Clock::time_point begin)
      : k_(k), map_(map), library_(library), goal_(goal), options_(options), begin_(begin),
        velocities_(lattice_velocities(library.lattice)), res_(library.lattice.resolution_m),
        tolerance_m_(goal_tolerance(goal, options)),
        heuristic_(map, goal.position_m, tolerance_m_),
        goal_component_(map.component(goal.position_m[0], goal.position_m[1])),
        goal_velocity_(velocity_index(velocities_, goal.velocity_mps)),
        weight_(options.heuristic_weight) {
    // A goal at rest is reached at rest; a moving one from any lattice velocity near its own (the
    // regenerated last segment makes up the difference), or the search would hunt for one heading.
    const bool moving_goal = std::hypot(goal.velocity_mps[0], goal.velocity_mps[1]) > 1e-9;
    for (int i = 0; i < static_cast<int>(velocities_.size()); ++i) {
      const double dv = std::hypot(velocities_[i][0] - goal.velocity_mps[0], velocities_[i][1] - goal.velocity_mps[1]);
      ends_goal_.push_back(i == goal_velocity_ || (moving_goal && dv <= kGoalVelocityTolerance_mps));
    }
    nodes_.reserve(1 << 16);
    by_start_.resize(velocities_.size());
    // Primitive velocities are lattice velocities: look them up exactly (the nearest one otherwise).
    std::map<std::array<double, 2>, int> exact;
    for (int i = 0; i < static_cast<int>(velocities_.size()); ++i) exact.emplace(velocities_[i], i);
    auto index_of = [&](const std::array<double, 2>& v) {
      const auto it = exact.find(v);
      return it != exact.end() ? it->second : velocity_index(velocities_, v);
    };
    for (int i = 0; i < static_cast<int>(library.primitives.size()); ++i) {
      const Primitive& p = library.primitives[i];
      by_start_[index_of(p.start_velocity_mps)].push_back(i);
      // Smoothness: the time a lean-limited acceleration takes for the primitive's change of velocity.
      const double dv = std::hypot(p.end_velocity_mps[0] - p.start_velocity_mps[0], p.end_velocity_mps[1] - p.start_velocity_mps[1]);
      smoothness_s_.push_back(options.smoothness_weight * dv / (k.gravity_mps2 * std::tan(library.lattice.lean_limit_rad)));
      speeds_.push_back(std::max(std::hypot(p.start_velocity_mps[0], p.start_velocity_mps[1]),
                                 std::hypot(p.end_velocity_mps[0], p.end_velocity_mps[1])));
      steps_.push_back({std::lround(p.displacement_m[0] / res_), std::lround(p.displacement_m[1] / res_),
                        index_of(p.end_velocity_mps)});
    }
  }

  [[nodiscard]] bool connected(double x, double y) const {
    return goal_component_ != 0 && map_.component(x, y) == goal_component_;
  }

  /// Adds a start state reached from the measured start by `segment` (none: the start is this state).
  void add_start(const NodeKey& key, std::optional<PlanarSegment> segment, double cost) {
    if (auto it = nodes_.find(key.packed()); it != nodes_.end() && it->second.g <= cost) return;
    nodes_[key.packed()] = {cost, key.packed(), -1, key, false, false};
    if (segment) first_segments_[key.packed()] = *segment; else first_segments_.erase(key.packed());
    open_.push({cost + weight_ * h(key), cost, key.packed()});
  }

  [[nodiscard]] const std::vector<std::array<double, 2>>& velocities() const { return velocities_; }

  /// Runs ARA* (or one weighted A*) to the end of the budget; the best path found, if any.
  std::optional<LatticePath> run(PlanResult& result) {
    std::optional<LatticePath> best;
    for (;;) {
      const Outcome outcome = improve(result);
      if (outcome == Outcome::kSolved) {
        best = extract();
        result.final_weight = weight_;
        ++result.solutions;
      }
      if (outcome != Outcome::kSolved || !options_.anytime || weight_ <= 1.0) {
        if (!best) result.status = outcome == Outcome::kBudget ? PlanStatus::kBudgetExhausted : PlanStatus::kGoalUnreachable;
        return best;
      }
      weight_ = std::max(1.0, weight_ - options_.weight_step);
      reopen();
    }
  }

 private:
  enum class Outcome { kSolved, kExhausted, kBudget };

  [[nodiscard]] double elapsed_ms() const {
    return std::chrono::duration<double, std::milli>(Clock::now() - begin_).count();
  }
  [[nodiscard]] bool out_of_budget(long expansions) const {
    if (expansions > options_.max_expansions) return true;
    if (expansions % 256 != 0) return false;
    return elapsed_ms() > options_.time_budget_ms || (options_.stop_requested && options_.stop_requested());
  }

  /// Unweighted lower bound on the time to the goal from a state, s.
  [[nodiscard]] double h(const NodeKey& key) const {
    const double x = key.ix * res_, y = key.iy * res_;
    if (!connected(x, y)) return DistanceField::unreachable();
    const double dx = goal_.position_m[0] - x, dy = goal_.position_m[1] - y;
    const double euclid = std::max(0.0, std::sqrt(dx * dx + dy * dy) - tolerance_m_);
    return std::max(euclid, heuristic_.lower_bound_m(x, y)) / library_.lattice.speed_limit_mps;
  }

  /// The segment from a goal state to the exact goal (none when it is the goal), cached per state;
  /// empty optional-of-optional: this state cannot end the plan.
  const std::optional<std::optional<PlanarSegment>>& goal_connection(const NodeKey& key) {
    auto [it, inserted] = goal_connections_.try_emplace(key.packed());
    if (!inserted) return it->second;
    const std::array<double, 2> p{key.ix * res_, key.iy * res_};
    const std::array<double, 2>& v = velocities_[key.velocity];
    const double distance = std::hypot(goal_.position_m[0] - p[0], goal_.position_m[1] - p[1]);
    const double dv = std::hypot(goal_.velocity_mps[0] - v[0], goal_.velocity_mps[1] - v[1]);
    if (distance < 1e-9 && dv < 1e-12) {
      it->second.emplace(std::nullopt);
      return it->second;
    }
    const LatticeConfig& lattice = library_.lattice;
    const Regenerated last = shortest_primitive(k_, {p[0], v[0], 0, 0, 0}, {p[1], v[1], 0, 0, 0}, goal_.position_m,
                                                goal_.velocity_mps, lattice.lean_limit_rad, lattice.speed_limit_mps,
                                                std::max(1.0, 2.0 * distance / lattice.speed_limit_mps));
    if (last.status == SolveStatus::kOk &&
        check_collision(map_.field(), Chain{{last.segment}, 0.0}, k_, map_.footprint_radius_m()).collision_free) {
      it->second.emplace(last.segment);
    }
    return it->second;
  }

  void consider_goal(const NodeKey& key, double g) {
    if (!ends_goal_[key.velocity]) return;
    const double distance = std::hypot(goal_.position_m[0] - key.ix * res_, goal_.position_m[1] - key.iy * res_);
    if (distance > tolerance_m_ + 1e-9) return;
    const auto& connection = goal_connection(key);
    if (!connection) return;
    const double total = g + (*connection ? connection->value().duration_s() : 0.0);
    if (total >= goal_g_) return;
    goal_g_ = total;
    goal_node_ = key.packed();
    open_.push({goal_g_, goal_g_, kGoalKey});
  }

  Outcome improve(PlanResult& result) {
    while (!open_.empty()) {
      const OpenEntry top = open_.top();
      open_.pop();
      if (top.key == kGoalKey) {
        if (top.g == goal_g_) return Outcome::kSolved;
        continue;
      }
      if (top.f >= goal_g_) return Outcome::kSolved;  // nothing left can improve on the goal
      NodeInfo& node = nodes_[top.key];
      if (node.closed || top.g > node.g) continue;
      node.closed = true;
      ++result.expansions;
      if (out_of_budget(result.expansions)) return Outcome::kBudget;
      if (options_.record_reach) result.reach_m.push_back({float(node.key.ix * res_), float(node.key.iy * res_)});
      consider_goal(node.key, node.g);
      expand(node.key, node.g);
    }
    return goal_g_ < DistanceField::unreachable() ? Outcome::kSolved : Outcome::kExhausted;
  }

  void expand(const NodeKey key, const double g0) {
    const double x0 = key.ix * res_, y0 = key.iy * res_;
    for (int id : by_start_[key.velocity]) {
      const Primitive& p = library_.primitives[id];
      const NodeKey next{key.ix + steps_[id].ix, key.iy + steps_[id].iy, steps_[id].velocity};
      const double to_go = h(next);
      if (!std::isfinite(to_go)) continue;
      auto it = nodes_.find(next.packed());
      // Weighted A* leaves closed states be; ARA* remembers their improvements for the next weight.
      if (it != nodes_.end() && it->second.closed && !options_.anytime) continue;
      // The cheapest it could cost; skip the check when that cannot improve the state.
      if (it != nodes_.end() && g0 + p.cost >= it->second.g) continue;
      const CollisionReport check =
          check_collision(map_.field(), Chain{{translated(k_, p.segment, x0, y0)}, 0.0}, k_, map_.footprint_radius_m());
      if (!check.collision_free) continue;
      // Time, plus up to as much again where the clearance is below the margin (keep off walls where there is room).
      // At speed, the robot needs room to stop: the braking distance, as clearance.
      const double braking_m =
          options_.braking_decel_mps2 > 0.0 ? speeds_[id] * speeds_[id] / (2.0 * options_.braking_decel_mps2) : 0.0;
      if (check.min_clearance_m < braking_m) continue;
      const double margin = options_.clearance_margin_m;
      const double penalty = margin > 0.0 ? std::max(0.0, (margin - check.min_clearance_m) / margin) : 0.0;
      const double g = g0 + p.cost * (1.0 + options_.clearance_weight * penalty) + smoothness_s_[id];
      if (it != nodes_.end() && g >= it->second.g) continue;
      NodeInfo& n = it != nodes_.end() ? it->second : nodes_[next.packed()];
      const bool was_closed = n.closed;
      n.g = g, n.parent = key.packed(), n.primitive = id, n.key = next;
      if (was_closed) {
        if (!n.inconsistent) n.inconsistent = true, inconsistent_.push_back(next.packed());
      } else {
        open_.push({g + weight_ * to_go, g, next.packed()});
      }
    }
  }

  /// ARA*'s move to the next weight: OPEN := OPEN + INCONS with the new weight, CLOSED := empty.
  void reopen() {
    std::vector<std::uint64_t> keys = std::move(inconsistent_);
    inconsistent_.clear();
    for (; !open_.empty(); open_.pop()) {
      if (open_.top().key != kGoalKey && !nodes_.at(open_.top().key).closed) keys.push_back(open_.top().key);
    }
    for (auto& entry : nodes_) entry.second.closed = entry.second.inconsistent = false;
    std::sort(keys.begin(), keys.end());
    keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
    for (std::uint64_t key : keys) {
      const NodeInfo& n = nodes_.at(key);
      open_.push({n.g + weight_ * h(n.key), n.g, key});
    }
    open_.push({goal_g_, goal_g_, kGoalKey});
  }

  LatticePath extract() {
    LatticePath path;
    path.cost = goal_g_;
    for (std::uint64_t key = goal_node_;;) {
      const NodeInfo& n = nodes_.at(key);
      path.nodes.push_back(n.key);
      if (n.primitive < 0) break;
      path.primitives.push_back(n.primitive);
      key = n.parent;
    }
    std::reverse(path.nodes.begin(), path.nodes.end());
    std::reverse(path.primitives.begin(), path.primitives.end());
    if (auto it = first_segments_.find(path.nodes.front().packed()); it != first_segments_.end()) path.first = it->second;
    path.last = *goal_connection(path.nodes.back());
    return path;
  }

  const FlatConstants& k_;
  const PlanningMap& map_;
  const PrimitiveLibrary& library_;
  const PlanGoal goal_;
  const PlannerOptions& options_;
  const Clock::time_point begin_;
  const std::vector<std::array<double, 2>> velocities_;
  const double res_;
  const double tolerance_m_;
  const CoarseHeuristic heuristic_;
  const int goal_component_;
  const int goal_velocity_;
  std::vector<bool> ends_goal_;  // per lattice velocity: may a state at it end the search
  std::vector<std::vector<int>> by_start_;
  std::vector<NodeKey> steps_;  // per primitive: its lattice displacement and end velocity
  std::vector<double> speeds_;  // per primitive: the larger of its end speeds
  std::vector<double> smoothness_s_;  // per primitive: its smoothness cost, s
  std::unordered_map<std::uint64_t, NodeInfo> nodes_;
  std::unordered_map<std::uint64_t, PlanarSegment> first_segments_;
  std::unordered_map<std::uint64_t, std::optional<std::optional<PlanarSegment>>> goal_connections_;
  std::priority_queue<OpenEntry> open_;
  std::vector<std::uint64_t> inconsistent_;
  double weight_;  // the current heuristic weight; ARA* lowers it
  double goal_g_ = DistanceField::unreachable();
  std::uint64_t goal_node_ = 0;
};

/// The lattice states a measured start connects to: around where its motion leads in half a second, at
/// its nearest lattice velocity (and at rest), each reached by a regenerated segment that is collision-free.
void add_start_states(const FlatConstants& k, const PlanningMap& map, const LatticeConfig& lattice,
                      const AxisState& sx, const AxisState& sy, LatticeSearch& search) {
  const double res = lattice.resolution_m;
  const bool at_rest = std::hypot(sx.v_mps, sy.v_mps) < 0.05;
  const long cx = std::lround(sx.x_m / res), cy = std::lround(sy.x_m / res);
  const bool on_lattice = at_rest && std::hypot(sx.x_m - cx * res, sy.x_m - cy * res) < 1e-6 &&
                          std::hypot(sx.v_mps, sy.v_mps) < 1e-9 && std::abs(sx.lean_rad) + std::abs(sy.lean_rad) < 1e-12 &&
                          std::abs(sx.lean_rate_radps) + std::abs(sy.lean_rate_radps) < 1e-12;
  if (on_lattice) {
    search.add_start({cx, cy, 0}, std::nullopt, 0.0);
    return;
  }
  const double lead_s = at_rest ? 0.0 : 0.5;
  const long lx = std::lround((sx.x_m + sx.v_mps * lead_s) / res), ly = std::lround((sy.x_m + sy.v_mps * lead_s) / res);
  std::vector<int> velocity_choices{at_rest ? 0 : velocity_index(search.velocities(), {sx.v_mps, sy.v_mps})};
  if (velocity_choices[0] != 0) velocity_choices.push_back(0);
  for (int v : velocity_choices) {
    for (long dy = -1; dy <= 1; ++dy) {
      for (long dx = -1; dx <= 1; ++dx) {
        const NodeKey key{lx + dx, ly + dy, v};
        const std::array<double, 2> p{key.ix * res, key.iy * res};
        if (!search.connected(p[0], p[1])) continue;
        const double distance = std::hypot(p[0] - sx.x_m, p[1] - sy.x_m);
        const Regenerated first = shortest_primitive(k, sx, sy, p, search.velocities()[v], lattice.lean_limit_rad,
                                                     lattice.speed_limit_mps,
                                                     std::max(0.5, 2.0 * distance / lattice.speed_limit_mps));
        if (first.status != SolveStatus::kOk) continue;
        if (!check_collision(map.field(), Chain{{first.segment}, 0.0}, k, map.footprint_radius_m()).collision_free) continue;
        search.add_start(key, first.segment, first.segment.duration_s());
      }
    }
  }
}

/// The path as one chain of segments: the regenerated ends around the translated primitives.
Chain primitive_chain(const FlatConstants& k, const PrimitiveLibrary& library, const LatticePath& path) {
  const double res = library.lattice.resolution_m;
  Chain chain;
  if (path.first) chain.segments.push_back(*path.first);
  for (std::size_t i = 0; i < path.primitives.size(); ++i) {
    chain.segments.push_back(translated(k, library.primitives[path.primitives[i]].segment, path.nodes[i].ix * res,
                                        path.nodes[i].iy * res));
  }
  if (path.last) chain.segments.push_back(*path.last);
  if (chain.segments.empty()) chain.segments.push_back(PlanarSegment{});  // the start is the goal: stay
  return chain;
}

}  // namespace

PlanResult plan_on_lattice(const FlatConstants& k, const PlanningMap& map, const PrimitiveLibrary& library,
                           const AxisState& start_x, const AxisState& start_y, const std::array<double, 2>& goal_m,
                           const PlannerOptions& options) {
  return plan_on_lattice(k, map, library, start_x, start_y, PlanGoal{goal_m, {0.0, 0.0}}, options);
}

PlanResult plan_on_lattice(const FlatConstants& k, const PlanningMap& map, const PrimitiveLibrary& library,
                           const AxisState& start_x, const AxisState& start_y, const PlanGoal& goal,
                           const PlannerOptions& options) {
  const auto begin = Clock::now();
  auto elapsed_ms = [&] { return std::chrono::duration<double, std::milli>(Clock::now() - begin).count(); };
  PlanResult result;
  const ClearanceField& field = map.field();
  const double radius = map.footprint_radius_m();
  const auto finish = [&](PlanStatus status) {
    result.status = status;
    result.planning_time_ms = elapsed_ms();
    return result;
  };
  if (!field.footprint_free(start_x.x_m, start_y.x_m, radius)) return finish(PlanStatus::kStartInCollision);
  if (!field.footprint_free(goal.position_m[0], goal.position_m[1], radius)) return finish(PlanStatus::kGoalInCollision);
  const LatticeConfig& lattice = library.lattice;
  LatticeSearch search(k, map, library, goal, options, begin);
  if (!search.connected(start_x.x_m, start_y.x_m)) return finish(PlanStatus::kGoalUnreachable);
  add_start_states(k, map, lattice, start_x, start_y, search);
  const std::optional<LatticePath> path = search.run(result);
  if (!path) return finish(result.status);

  const double res = lattice.resolution_m;
  for (const NodeKey& n : path->nodes) result.keyframes_m.push_back({n.ix * res, n.iy * res});
  TrajectoryBuildRequest request;
  request.start_x = start_x, request.start_y = start_y;
  request.goal_m = goal.position_m, request.goal_velocity_mps = goal.velocity_mps;
  request.limits = {lattice.lean_limit_rad, lattice.speed_limit_mps};
  request.footprint_radius_m = radius;
  request.fallback = primitive_chain(k, library, *path);
  request.smooth = options.smooth && path->nodes.size() >= 2;
  // Interior keyframes: the lattice states (the first one only when a segment leads to it), not the
  // last: the goal keyframe ends the chain.
  for (std::size_t i = path->first ? 0 : 1; i + 1 < path->nodes.size(); ++i) {
    request.waypoints.push_back({result.keyframes_m[i], search.velocities()[path->nodes[i].velocity]});
  }
  const TrajectoryBuild built = build_trajectory(k, field, request);
  if (!built.ok) return finish(PlanStatus::kSmoothingFailed);
  result.chain = built.chain;
  result.min_clearance_m = built.min_clearance_m;
  result.smoothed = built.smoothed;
  return finish(PlanStatus::kOk);
}

}  // namespace flatnav
