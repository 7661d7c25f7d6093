#include "flatnav/maps/footprint_grid.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <vector>

namespace flatnav {
namespace {

constexpr const int* kDx = kGridDx;
constexpr const int* kDy = kGridDy;
constexpr float kStep[8] = {1.0f, 1.0f, 1.0f, 1.0f, float(M_SQRT2), float(M_SQRT2), float(M_SQRT2), float(M_SQRT2)};

/// The direction index of a step (dx, dy) in {-1, 0, 1}^2 other than (0, 0).
int direction_of(int dx, int dy) {
  for (int d = 0; d < 8; ++d) {
    if (kDx[d] == dx && kDy[d] == dy) return d;
  }
  return -1;
}

}  // namespace

FootprintGrid::FootprintGrid(const ClearanceField& field, double radius_m, double margin_m)
    : width_(field.width()),
      height_(field.height()),
      resolution_m_(field.resolution_m()),
      origin_x_m_(field.origin_x_m()),
      origin_y_m_(field.origin_y_m()),
      radius_m_(radius_m) {
  const double needed = radius_m + margin_m, res = resolution_m_;
  // Open cells, three rows at a time (below, this, above) in a frame one cell wider (closed), so that
  // neighbours need no bounds checks: a row's moves need only its neighbouring rows.
  const int padded_width = width_ + 2;
  std::vector<std::uint8_t> open_rows(std::size_t(3) * padded_width, 0);
  const auto open_row = [&](int iy) { return open_rows.data() + std::size_t((iy + 3) % 3) * padded_width + 1; };
  const auto fill_open_row = [&](int iy) {
    std::uint8_t* row = open_row(iy);
    if (iy < 0 || iy >= height_) return static_cast<void>(std::fill(row - 1, row + width_ + 1, 0));
    const float* distance = field.cell_distances_m() + std::size_t(iy) * width_;
    for (int ix = 0; ix < width_; ++ix) {
      // The centre's exact clearance lies within [D - res/sqrt(2), D - res/2] of the centre-to-centre
      // distance D: only the band between needs the exact query.
      const double d = distance[ix];
      bool fits = d - res * M_SQRT1_2 > needed;
      if (!fits && d - 0.5 * res > needed) {
        const auto c = center_m(ix, iy);
        fits = field.clearance_m(c[0], c[1], needed + res) > needed;
      }
      row[ix] = fits;
    }
  };
  labels_ = detail::ZeroedArray<std::int32_t>(std::size_t(width_) * height_, detail::Pages::kHuge);
  moves_ = detail::ZeroedArray<std::uint8_t>(labels_.size(), detail::Pages::kHuge);
  fill_open_row(-1), fill_open_row(0);
  for (int iy = 0; iy < height_; ++iy) {
    fill_open_row(iy + 1);
    write_moves(open_row(iy), open_row(iy + 1), open_row(iy - 1), moves_.data() + index(0, iy),
                labels_.data() + index(0, iy));
  }
  label_components();
}

void FootprintGrid::write_moves(const std::uint8_t* __restrict row, const std::uint8_t* __restrict above,
                                const std::uint8_t* __restrict below, std::uint8_t* __restrict moves,
                                std::int32_t* __restrict labels) const {
  // Per direction d (kGridDx/kGridDy): into a free cell, and diagonally only past two free side cells
  // (no corner cutting). Open cells are 0 or 1, so the bits combine without branches (vectorized).
  static_assert(kGridDx[0] == 1 && kGridDx[1] == -1 && kGridDy[2] == 1 && kGridDy[3] == -1);
  static_assert(kGridDx[4] == 1 && kGridDy[4] == 1 && kGridDx[5] == 1 && kGridDy[5] == -1);
  static_assert(kGridDx[6] == -1 && kGridDy[6] == 1 && kGridDx[7] == -1 && kGridDy[7] == -1);
  for (int ix = 0; ix < width_; ++ix) {
    const unsigned east = row[ix + 1], west = row[ix - 1], north = above[ix], south = below[ix];
    const unsigned mask = east | west << 1 | north << 2 | south << 3 | (above[ix + 1] & east & north) << 4 |
                          (below[ix + 1] & east & south) << 5 | (above[ix - 1] & west & north) << 6 |
                          (below[ix - 1] & west & south) << 7;
    moves[ix] = static_cast<std::uint8_t>(row[ix] ? mask : 0u);
    labels[ix] = -static_cast<std::int32_t>(row[ix]);  // -1: free, not labelled yet
  }
}

void FootprintGrid::label_components() {
  // Union-find over the cells in scan order, each free cell joined to the free neighbours before it
  // that a side move reaches (west, south); labels_ holds parent + 1 with every parent at or before
  // its cell. A diagonal move joins nothing new: it passes two free side cells, which side moves join
  // to both its ends (in the coarse grid too: a block's diagonal move is a cell's, past two cells of
  // the side blocks). A second scan then numbers the components in the order of their first cells.
  const auto find = [this](std::int32_t i) {
    while (labels_[i] - 1 != i) {
      const std::int32_t parent = labels_[i] - 1, grandparent = labels_[parent] - 1;
      labels_[i] = grandparent + 1;  // path halving
      i = grandparent;
    }
    return i;
  };
  constexpr unsigned kWest = 1u << 1, kSouth = 1u << 3;
  static_assert(kGridDx[1] == -1 && kGridDy[1] == 0 && kGridDx[3] == 0 && kGridDy[3] == -1);
  const std::int32_t cells = width_ * height_;
  // A run of cells joined westward is one set: its cells take the run's parent, kept in a register
  // (`current`, the set's root + 1 once it is joined), not read back from the cell before. The cells
  // below mostly share a parent: one this run has been joined with already needs no union again.
  std::int32_t joined = 0, current = 0;
  for (std::int32_t i = 0; i < cells; ++i) {
    if (labels_[i] == 0) continue;
    const std::uint8_t moves = moves_[std::size_t(i)];
    if (!(moves & kWest)) current = i + 1, joined = 0;  // a set of its own
    labels_[i] = current;
    if (!(moves & kSouth)) continue;
    const std::int32_t below = labels_[i - width_];
    if (below == current || below == joined) continue;  // same set already
    joined = below;
    const std::int32_t a = find(i), b = find(i - width_);
    if (a != b) labels_[std::max(a, b)] = std::min(a, b) + 1;  // the later root under the earlier
    current = std::min(a, b) + 1;
  }
  std::int32_t label = 0;
  for (std::int32_t i = 0; i < cells; ++i) {
    if (labels_[i] == 0) continue;
    const std::int32_t parent = labels_[i] - 1;  // before i, so already numbered, unless i is a root
    labels_[i] = parent == i ? ++label : labels_[parent];
  }
}

FootprintGrid FootprintGrid::coarsened(int block) const {
  FootprintGrid c;
  c.width_ = (width_ + block - 1) / block;
  c.height_ = (height_ + block - 1) / block;
  c.resolution_m_ = resolution_m_ * block;
  c.origin_x_m_ = origin_x_m_;
  c.origin_y_m_ = origin_y_m_;
  c.radius_m_ = radius_m_;
  c.labels_ = detail::ZeroedArray<std::int32_t>(std::size_t(c.width_) * c.height_, detail::Pages::kHuge);
  c.moves_ = detail::ZeroedArray<std::uint8_t>(c.labels_.size(), detail::Pages::kHuge);
  // A move leaves its block only from a cell on the block's rim, and then by one block at most. Which
  // block it reaches depends on the move and on which rims the cell is on (first or last column, first
  // or last row of its block): a table from the cell's moves to its block's, per rim class.
  const auto rim_class = [block](int r) { return (r == 0 ? 1 : 0) | (r == block - 1 ? 2 : 0); };
  std::array<std::array<std::uint8_t, 256>, 16> block_moves{};
  for (int cls = 0; cls < 16; ++cls) {
    for (int d = 0; d < 8; ++d) {
      const int rx = cls & 3, ry = cls >> 2;
      const int sx = kDx[d] < 0 && (rx & 1) ? -1 : kDx[d] > 0 && (rx & 2) ? 1 : 0;
      const int sy = kDy[d] < 0 && (ry & 1) ? -1 : kDy[d] > 0 && (ry & 2) ? 1 : 0;
      if (sx == 0 && sy == 0) continue;
      const auto bit = std::uint8_t(1u << direction_of(sx, sy));
      for (int mask = 0; mask < 256; ++mask)
        if (mask & (1 << d)) block_moves[cls][mask] |= bit;
    }
  }
  // Only rim cells' moves can leave a block: in a row inside the blocks, only the first and last
  // cells of each block are looked at (the others' moves stay inside, and their class maps them to none).
  for (int iy = 0, by = 0, ry = 0; iy < height_; ++iy, ry == block - 1 ? (ry = 0, ++by) : ++ry) {
    const int row_class = rim_class(ry) << 2;
    const bool rim_row = row_class != 0;
    const std::int32_t* label = labels_.data() + index(0, iy);
    const std::uint8_t* moves = moves_.data() + index(0, iy);
    for (int bx = 0; bx < c.width_; ++bx) {
      const int x0 = bx * block, n = std::min(block, width_ - x0);
      bool any_free = false;
      for (int r = 0; r < n; ++r) any_free |= label[x0 + r] != 0;
      if (!any_free) continue;
      std::uint8_t block_move = 0;
      const auto add = [&](int r) { block_move |= block_moves[std::size_t(row_class | rim_class(r))][moves[x0 + r]]; };
      if (rim_row) {
        for (int r = 0; r < n; ++r) add(r);
      } else {
        add(0);
        if (n == block) add(block - 1);
      }
      const std::size_t coarse_cell = c.index(bx, by);
      c.labels_[coarse_cell] = -1;
      c.moves_[coarse_cell] |= block_move;
    }
  }
  c.label_components();
  return c;
}

CellIndex FootprintGrid::cell_of(double x_m, double y_m) const {
  return {static_cast<int>(std::floor((x_m - origin_x_m_) / resolution_m_)),
          static_cast<int>(std::floor((y_m - origin_y_m_) / resolution_m_))};
}

std::optional<CellIndex> FootprintGrid::free_cell_near(double x_m, double y_m) const {
  const CellIndex c = cell_of(x_m, y_m);
  if (free(c.ix, c.iy)) return c;
  std::optional<CellIndex> best;
  double best_d = std::numeric_limits<double>::infinity();
  for (int dy = -2; dy <= 2; ++dy) {
    for (int dx = -2; dx <= 2; ++dx) {
      if (!free(c.ix + dx, c.iy + dy)) continue;
      const auto p = center_m(c.ix + dx, c.iy + dy);
      const double d = (p[0] - x_m) * (p[0] - x_m) + (p[1] - y_m) * (p[1] - y_m);  // squared suffices
      if (d < best_d) best_d = d, best = CellIndex{c.ix + dx, c.iy + dy};
    }
  }
  return best;
}

int FootprintGrid::component_near(double x_m, double y_m) const {
  const auto c = free_cell_near(x_m, y_m);
  return c ? component(c->ix, c->iy) : 0;
}

GoalDistance::GoalDistance(const FootprintGrid& grid, detail::Pages pages)
    : grid_(grid),
      cells_(std::size_t(grid.width()) * grid.height(), pages),
      pages_(pages),
      cost_{nullptr},
      step_factor_(std::size_t(grid.width()) * grid.height(), pages),
      factored_cost_{nullptr} {}

GoalDistance::GoalDistance(const FootprintGrid& grid, const std::array<double, 2>& goal_m,
                           const std::array<double, 2>& toward_m, GoalDistance* guide, const ClearanceCost& cost,
                           const Deadline& deadline)
    : GoalDistance(grid) {
  restart(goal_m, toward_m, guide, cost, deadline);
}

bool GoalDistance::same_cost(const ClearanceCost& a, const ClearanceCost& b) {
  return a.field == b.field && a.margin_m == b.margin_m && a.weight == b.weight && a.cell_slack_m == b.cell_slack_m;
}

void GoalDistance::use_cost(const ClearanceCost& cost) {
  cost_ = charges(cost) ? cost : ClearanceCost{nullptr};
  // Step factors depend on the cost and the cell only: they stay while the cost does.
  if (same_cost(cost_, factored_cost_)) return;
  for (std::int32_t cell : factored_) step_factor_[cell] = 0.0f;
  factored_.clear();
  factored_cost_ = cost_;
}

void GoalDistance::prefill_step_factors(const ClearanceCost& cost) {
  use_cost(cost);
  if (!cost_.field) return;
  for (int iy = 0; iy < grid_.height(); ++iy)
    for (int ix = 0; ix < grid_.width(); ++ix)
      if (grid_.free(ix, iy)) static_cast<void>(step_factor(grid_.index(ix, iy)));
}

bool GoalDistance::searches(const std::array<double, 2>& goal_m, const ClearanceCost& cost) const {
  const ClearanceCost c = charges(cost) ? cost : ClearanceCost{nullptr};
  return has_goal_ && goal_m == goal_m_ && same_cost(c, cost_) && weight_of(cost) == heuristic_weight_;
}

void GoalDistance::restart(const std::array<double, 2>& goal_m, const std::array<double, 2>& toward_m,
                           GoalDistance* guide, const ClearanceCost& cost, const Deadline& deadline) {
  // A new epoch: every cell's mark is now older, so unreached, at once, whatever the last search touched.
  if (epoch_ >= kLastEpoch) {
    cells_ = detail::ZeroedArray<CellSearch>(std::size_t(grid_.width()) * grid_.height(), pages_);
    epoch_ = 0;
  }
  ++epoch_;
  open_.clear();
  use_cost(cost);
  guide_ = guide;
  // The guide's cells are larger: its distances may pass ours by about two of its cells.
  guide_slack_m_ = guide ? 2.0 * M_SQRT2 * guide->grid_.resolution_m() : 0.0;
  goal_m_ = goal_m;
  focus_ = grid_.cell_of(toward_m[0], toward_m[1]);
  heuristic_weight_ = weight_of(cost);
  settled_count_ = 0;
  deadline_ = deadline, expired_ = false;
  has_goal_ = true;
  seed_goal();
}

void GoalDistance::seed_goal() {
  // The goal point need not be a cell centre: its cell starts at its distance to it, or, when the
  // footprint clears the point but not that cell's centre, the free cells around it do.
  const CellIndex g = grid_.cell_of(goal_m_[0], goal_m_[1]);
  const int reach = grid_.free(g.ix, g.iy) ? 0 : 2;
  for (int dy = -reach; dy <= reach; ++dy) {
    for (int dx = -reach; dx <= reach; ++dx) {
      const int x = g.ix + dx, y = g.iy + dy;
      if (!grid_.free(x, y)) continue;
      const auto c = grid_.center_m(x, y);
      const float start = float(std::hypot(c[0] - goal_m_[0], c[1] - goal_m_[1]) / grid_.resolution_m());
      const std::size_t cell = grid_.index(x, y);
      if (!reached(cell) || start < cells_[cell].distance) cells_[cell].distance = start;
      cells_[cell].mark = 2 * epoch_;
      push(cell, x, y, start);
    }
  }
}

float GoalDistance::heuristic_cells(int ix, int iy) const {
  const int dx = std::abs(ix - focus_.ix), dy = std::abs(iy - focus_.iy);
  const float bound = float(std::max(dx, dy) + (M_SQRT2 - 1.0) * std::min(dx, dy));
  if (!guide_) return bound;
  const auto c = grid_.center_m(ix, iy);
  const double guided = (guide_->distance_m(c[0], c[1]) - guide_slack_m_) / grid_.resolution_m();
  return float(std::max(double(bound), std::min(guided, 1e30)));
}

float GoalDistance::weight_of(const ClearanceCost& cost) { return float(std::max(1.0, cost.heuristic_weight)); }

bool GoalDistance::charges(const ClearanceCost& cost) { return cost.field && cost.margin_m > 0.0 && cost.weight > 0.0; }

float GoalDistance::step_factor(std::size_t cell) {
  if (!cost_.field) return 1.0f;
  const float factor = step_factor_[cell];
  return factor != 0.0f ? factor : compute_step_factor(cell);
}

float GoalDistance::compute_step_factor(std::size_t cell) {
  factored_.push_back(static_cast<std::int32_t>(cell));
  const int w = grid_.width();
  const auto c = grid_.center_m(static_cast<int>(cell % w), static_cast<int>(cell / w));
  const double radius = grid_.radius_m();
  const double beyond = cost_.field->clearance_m(c[0], c[1], radius + cost_.margin_m + grid_.resolution_m()) - radius +
                        cost_.cell_slack_m;
  const float factor = float(1.0 + cost_.weight * std::max(0.0, cost_.margin_m - beyond) / cost_.margin_m);
  step_factor_[cell] = factor;
  return factor;
}

std::uint64_t GoalDistance::milli(float f) {
  return static_cast<std::uint64_t>(double(f) * 1000.0 + 0.5);  // f >= 0: rounded, without libm's llround
}

void GoalDistance::push(std::size_t cell, int ix, int iy, float g) {
  const float f = g + heuristic_weight_ * heuristic_cells(ix, iy);
  open_.push(milli(f), static_cast<std::int32_t>(cell));
}

void GoalDistance::settle_until(std::size_t target) {
  constexpr long kCellsPerClockRead = 16;
  if (expired_) return;
  if (!settled(target)) refocus(target);
  while (!settled(target) && !open_.empty()) {
    if (++pops_ % kCellsPerClockRead == 0 && deadline_.passed()) {
      expired_ = true;
      return;
    }
    settle_top();
  }
}

void GoalDistance::refocus(std::size_t target) {
  // Only toward a cell far from the focus against its own distance from the goal: a cell near the
  // goal asked after the start (the search nears the goal off the route) turns the search, while
  // cells asked all about a frontier (a finer search guided by this one) do not turn it back and forth.
  constexpr int kNearFocusCells = 2;
  constexpr double kTurnShare = 0.25;
  const int w = grid_.width();
  const CellIndex cell{static_cast<int>(target % w), static_cast<int>(target / w)};
  const CellIndex goal = grid_.cell_of(goal_m_[0], goal_m_[1]);
  const int from_focus = std::max(std::abs(cell.ix - focus_.ix), std::abs(cell.iy - focus_.iy));
  const int from_goal = std::max(std::abs(cell.ix - goal.ix), std::abs(cell.iy - goal.iy));
  if (guide_ || from_focus <= kNearFocusCells || from_focus <= kTurnShare * from_goal) return;
  focus_ = cell;
  // Each entry at its cell's distance now: an entry left from a longer distance sorts with the live one,
  // and whichever comes first settles the cell at that distance.
  open_.rekey([&](std::int32_t cell) {
    return milli(cells_[cell].distance + heuristic_weight_ * heuristic_cells(cell % w, cell / w));
  });
}

void GoalDistance::settle_top() {
  const int w = grid_.width();
  const std::int32_t top = open_.pop();
  if (settled(top)) return;
  cells_[top].mark = 2 * epoch_ + 1;
  ++settled_count_;
  const int x = top % w, y = top / w;
  const float g = cells_[top].distance;
  const std::uint8_t moves = grid_.moves(top);
  for (int d = 0; d < 8; ++d) {
    if (!(moves & (1u << d))) continue;
    const std::size_t next = grid_.index(x + kDx[d], y + kDy[d]);
    if (settled(next)) continue;
    const float candidate = g + kStep[d] * step_factor(next);
    if (reached(next) && candidate >= cells_[next].distance) continue;
    cells_[next].distance = candidate;
    cells_[next].mark = 2 * epoch_;
    push(next, x + kDx[d], y + kDy[d], candidate);
  }
}

double GoalDistance::cell_distance_m(CellIndex cell) {
  if (!grid_.free(cell.ix, cell.iy)) return std::numeric_limits<double>::infinity();
  const std::size_t i = grid_.index(cell.ix, cell.iy);
  settle_until(i);
  return settled(i) ? cells_[i].distance * grid_.resolution_m() : std::numeric_limits<double>::infinity();
}

double GoalDistance::via_centre_m(CellIndex cell, double x_m, double y_m, double cell_m) const {
  const auto c = grid_.center_m(cell.ix, cell.iy);
  const double dx = c[0] - x_m, dy = c[1] - y_m;
  return std::sqrt(dx * dx + dy * dy) + cell_m;
}

double GoalDistance::distance_m(double x_m, double y_m) {
  const auto cell = grid_.free_cell_near(x_m, y_m);
  if (!cell) return std::numeric_limits<double>::infinity();
  return via_centre_m(*cell, x_m, y_m, cell_distance_m(*cell));
}

std::optional<double> GoalDistance::settled_distance_m(double x_m, double y_m) const {
  const CellIndex cell = grid_.cell_of(x_m, y_m);
  if (!grid_.free(cell.ix, cell.iy)) return std::nullopt;
  const std::size_t i = grid_.index(cell.ix, cell.iy);
  if (!settled(i)) return std::nullopt;
  return via_centre_m(cell, x_m, y_m, cells_[i].distance * grid_.resolution_m());
}

std::vector<std::array<double, 2>> GoalDistance::path_from(double x_m, double y_m) {
  std::vector<std::array<double, 2>> path;
  const auto start = grid_.free_cell_near(x_m, y_m);
  if (!start || !std::isfinite(cell_distance_m(*start))) return path;
  int x = start->ix, y = start->iy;
  path.push_back(grid_.center_m(x, y));
  // Downhill over settled cells: a settled cell's predecessor on its shortest path is settled too.
  for (;;) {
    const float here = cells_[grid_.index(x, y)].distance;
    int best = -1;
    float best_value = std::numeric_limits<float>::infinity();
    const float factor = step_factor(grid_.index(x, y));  // the cost of having stepped into this cell
    const std::uint8_t moves = grid_.moves(grid_.index(x, y));
    for (int d = 0; d < 8; ++d) {
      if (!(moves & (1u << d))) continue;
      const std::size_t next = grid_.index(x + kDx[d], y + kDy[d]);
      if (!settled(next) || cells_[next].distance >= here - 1e-4f) continue;
      const float value = cells_[next].distance + kStep[d] * factor;
      if (value < best_value) best_value = value, best = d;
    }
    if (best < 0) break;  // a cell the search started from, next to the goal
    x += kDx[best], y += kDy[best];
    path.push_back(grid_.center_m(x, y));
  }
  path.push_back(goal_m_);
  return path;
}

}  // namespace flatnav
