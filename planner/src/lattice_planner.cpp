#include "flatnav/planner/lattice_planner.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <queue>
#include <unordered_map>

#include "flatnav/maps/collision.hpp"
#include "flatnav/maps/distance_field.hpp"
#include "flatnav/primitives/auto_timing.hpp"

namespace flatnav {
namespace {

constexpr double kClearanceMargin_m = 0.3;  // below this clearance a primitive costs more (up to twice)
constexpr int kPinRounds = 4;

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
  int primitive = -1;  // from the parent; -1 at the start
  NodeKey key{};
  bool closed = false;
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

  CoarseHeuristic(const PlanningMap& map, const std::array<double, 2>& goal_m)
      : coarse(map.coarse()),
        distance(grid_distance_field(map.coarse(), map.coarse_passable(), map.coarse().cell_of(goal_m[0], goal_m[1]))),
        slack_m(2.0 * M_SQRT2 * map.coarse().resolution_m) {}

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

Keyframe position_keyframe(const std::array<double, 2>& p) {
  return {0.0, {KeyframeAxis{p[0], std::nullopt, std::nullopt, std::nullopt, std::nullopt},
                KeyframeAxis{p[1], std::nullopt, std::nullopt, std::nullopt, std::nullopt}}};
}

Keyframe rest_keyframe(const std::array<double, 2>& p) {
  return {0.0, {KeyframeAxis{p[0], 0.0, 0.0, 0.0, 0.0}, KeyframeAxis{p[1], 0.0, 0.0, 0.0, 0.0}}};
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

PlanResult plan_on_lattice(const FlatConstants& k, const PlanningMap& map,
                           const PrimitiveLibrary& library, const AxisState& start_x, const AxisState& start_y,
                           const std::array<double, 2>& goal_m, const PlannerOptions& options) {
  const ClearanceField& field = map.field();
  const auto begin = Clock::now();
  auto elapsed_ms = [&] { return std::chrono::duration<double, std::milli>(Clock::now() - begin).count(); };
  PlanResult result;
  const double radius = map.footprint_radius_m();  // the footprint the map's components were built for
  if (!field.footprint_free(start_x.x_m, start_y.x_m, radius)) {
    result.status = PlanStatus::kStartInCollision;
    return result;
  }
  if (!field.footprint_free(goal_m[0], goal_m[1], radius)) {
    result.status = PlanStatus::kGoalInCollision;
    return result;
  }
  const LatticeConfig& lattice = library.lattice;
  const double res = lattice.resolution_m;
  const auto velocities = lattice_velocities(lattice);
  std::vector<std::vector<int>> by_start(velocities.size());
  for (int i = 0; i < static_cast<int>(library.primitives.size()); ++i) {
    by_start[velocity_index(velocities, library.primitives[i].start_velocity_mps)].push_back(i);
  }
  const double v_max = lattice.speed_limit_mps;
  const CoarseHeuristic heuristic(map, goal_m);
  const int goal_component = map.component(goal_m[0], goal_m[1]);
  auto connected = [&](double x, double y) { return goal_component != 0 && map.component(x, y) == goal_component; };
  if (!connected(start_x.x_m, start_y.x_m)) {
    result.status = PlanStatus::kGoalUnreachable;
    result.planning_time_ms = elapsed_ms();
    return result;
  }
  auto h = [&](double x, double y) {
    if (!connected(x, y)) return DistanceField::unreachable();
    const double bound = std::max(std::hypot(goal_m[0] - x, goal_m[1] - y), heuristic.lower_bound_m(x, y));
    return options.heuristic_weight * bound / v_max;
  };

  // Start node: the lattice state nearest to where the measured motion leads in half a second.
  const bool at_rest = std::hypot(start_x.v_mps, start_y.v_mps) < 0.05;
  const double lead_s = at_rest ? 0.0 : 0.5;
  const NodeKey start{std::lround((start_x.x_m + start_x.v_mps * lead_s) / res),
                      std::lround((start_y.x_m + start_y.v_mps * lead_s) / res),
                      at_rest ? 0 : velocity_index(velocities, {start_x.v_mps, start_y.v_mps})};
  const NodeKey goal{std::lround(goal_m[0] / res), std::lround(goal_m[1] / res), 0};

  std::unordered_map<std::uint64_t, NodeInfo> nodes;
  std::priority_queue<OpenEntry> open;
  nodes[start.packed()] = {0.0, 0, -1, start, false};
  open.push({h(start.ix * res, start.iy * res), 0.0, start.packed()});
  bool found = false;
  while (!open.empty()) {
    const OpenEntry top = open.top();
    open.pop();
    NodeInfo& node = nodes[top.key];
    if (node.closed || top.g > node.g) continue;
    node.closed = true;
    const NodeKey key = node.key;
    if (key.ix == goal.ix && key.iy == goal.iy && key.velocity == 0) {
      found = true;
      break;
    }
    ++result.expansions;
    if (result.expansions > options.max_expansions ||
        (result.expansions % 256 == 0 && elapsed_ms() > options.time_budget_ms)) {
      result.status = PlanStatus::kBudgetExhausted;
      result.planning_time_ms = elapsed_ms();
      return result;
    }
    const double x0 = key.ix * res, y0 = key.iy * res, g0 = node.g;
    for (int id : by_start[key.velocity]) {
      const Primitive& p = library.primitives[id];
      const NodeKey next{key.ix + std::lround(p.displacement_m[0] / res), key.iy + std::lround(p.displacement_m[1] / res),
                         velocity_index(velocities, p.end_velocity_mps)};
      const double hx = next.ix * res, hy = next.iy * res;
      const double to_go = h(hx, hy);
      if (!std::isfinite(to_go)) continue;
      auto it = nodes.find(next.packed());
      if (it != nodes.end() && it->second.closed) continue;
      const CollisionReport check = check_collision(field, Chain{{translated(k, p.segment, x0, y0)}, 0.0}, k, radius);
      if (!check.collision_free) continue;
      // Time, plus up to as much again where the clearance is below the margin (keep off walls where there is room).
      const double penalty = std::max(0.0, (kClearanceMargin_m - check.min_clearance_m) / kClearanceMargin_m);
      const double g = g0 + p.cost * (1.0 + penalty);
      if (it != nodes.end() && g >= it->second.g) continue;
      nodes[next.packed()] = {g, top.key, id, next, false};
      open.push({g + to_go, g, next.packed()});
    }
  }
  if (!found) {
    result.status = PlanStatus::kGoalUnreachable;
    result.planning_time_ms = elapsed_ms();
    return result;
  }

  // Walk back: the primitives, in order.
  std::vector<const NodeInfo*> path;
  for (const NodeInfo* n = &nodes[goal.packed()];; n = &nodes[n->parent]) {
    path.push_back(n);
    if (n->primitive < 0) break;
  }
  std::reverse(path.begin(), path.end());
  for (const NodeInfo* n : path) result.keyframes_m.push_back({n->key.ix * res, n->key.iy * res});

  // The raw chain: measured start -> start node (regenerated), the primitives, lattice goal -> exact goal.
  Chain raw;
  const std::array<double, 2> start_node{start.ix * res, start.iy * res};
  const std::array<double, 2> start_velocity = velocities[start.velocity];
  // A start within a micrometre of its lattice state, at rest and upright, needs no connecting segment.
  const bool start_on_lattice = at_rest && std::hypot(start_x.x_m - start_node[0], start_y.x_m - start_node[1]) < 1e-6 &&
                                std::hypot(start_x.v_mps, start_y.v_mps) < 1e-9 &&
                                std::abs(start_x.lean_rad) + std::abs(start_y.lean_rad) < 1e-12;
  if (!start_on_lattice) {
    const double distance = std::hypot(start_node[0] - start_x.x_m, start_node[1] - start_y.x_m);
    const Regenerated first = shortest_primitive(k, start_x, start_y, start_node, start_velocity,
                                                 lattice.lean_limit_rad, lattice.speed_limit_mps,
                                                 std::max(0.5, 2.0 * distance / v_max));
    if (first.status != SolveStatus::kOk) {
      result.status = PlanStatus::kSmoothingFailed;
      return result;
    }
    raw.segments.push_back(first.segment);
  }
  for (std::size_t i = 1; i < path.size(); ++i) {
    const NodeKey& from = path[i - 1]->key;
    raw.segments.push_back(
        translated(k, library.primitives[path[i]->primitive].segment, from.ix * res, from.iy * res));
  }
  const std::array<double, 2> goal_node{goal.ix * res, goal.iy * res};
  if (std::hypot(goal_m[0] - goal_node[0], goal_m[1] - goal_node[1]) > 1e-9) {
    const AxisState gx{goal_node[0], 0.0, 0.0, 0.0, 0.0}, gy{goal_node[1], 0.0, 0.0, 0.0, 0.0};
    const Regenerated last = shortest_primitive(k, gx, gy, goal_m, {0.0, 0.0}, lattice.lean_limit_rad,
                                                lattice.speed_limit_mps, 1.0);
    if (last.status != SolveStatus::kOk) {
      result.status = PlanStatus::kSmoothingFailed;
      return result;
    }
    raw.segments.push_back(last.segment);
  }
  if (raw.segments.empty()) raw.segments.push_back(PlanarSegment{});  // start is the goal: stay
  const CollisionReport raw_check = check_collision(field, raw, k, radius);

  Chain best = raw;
  result.min_clearance_m = raw_check.min_clearance_m;
  if (options.smooth && path.size() >= 2) {
    // One chain through the keyframes, re-timed: measured start, lattice positions, exact goal at rest.
    std::vector<Keyframe> keyframes{keyframe_at_state(0.0, start_x, start_y)};
    for (std::size_t i = start_on_lattice ? 1 : 0; i + 1 < path.size(); ++i) {
      keyframes.push_back(position_keyframe({path[i]->key.ix * res, path[i]->key.iy * res}));
    }
    keyframes.push_back(rest_keyframe(goal_m));
    AutoTimingOptions timing{{lattice.lean_limit_rad, lattice.speed_limit_mps}};
    for (int round = 0; round < kPinRounds; ++round) {
      const AutoTimingResult smooth = auto_time_chain(k, keyframes, timing);
      if (smooth.status != SolveStatus::kOk) break;
      const CollisionReport check = check_collision(field, smooth.solution.chain, k, radius);
      if (check.collision_free) {
        // Both are C4, within the limits and checked; the limit enforcement of auto-timing can be
        // conservative, so the smooth chain is kept unless the primitives themselves are faster.
        if (raw_check.collision_free && raw.duration_s() < smooth.solution.chain.duration_s()) break;
        best = smooth.solution.chain;
        result.min_clearance_m = check.min_clearance_m;
        result.smoothed = true;
        break;
      }
      // Pin the keyframes around the contact to their lattice velocities and try again.
      const std::vector<double> times = smooth.solution.chain.junction_times_s();
      const std::size_t segment =
          std::upper_bound(times.begin(), times.end(), check.first_contact_s) - times.begin() - 1;
      for (std::size_t j = segment; j <= std::min(segment + 1, keyframes.size() - 2); ++j) {
        if (j == 0) continue;  // the measured start is fixed already
        const std::size_t node = start_on_lattice ? j : j - 1;  // keyframe j is path[node]
        const std::array<double, 2> v = velocities[path[node]->key.velocity];
        for (int axis = 0; axis < 2; ++axis) {
          KeyframeAxis& a = keyframes[j].axes[axis];
          a.v_mps = v[axis];
          a.lean_rad = a.lean_rate_radps = a.lean_accel_radps2 = 0.0;
        }
      }
    }
  }
  if (!result.smoothed && !raw_check.collision_free) {
    result.status = PlanStatus::kSmoothingFailed;  // the regenerated ends touched something
    result.planning_time_ms = elapsed_ms();
    return result;
  }
  result.chain = best;
  result.chain.start_time_s = 0.0;
  result.status = PlanStatus::kOk;
  result.planning_time_ms = elapsed_ms();
  return result;
}

}  // namespace flatnav
