#include "flatnav/maps/clearance.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <thread>
#include <utility>
#include <vector>

#include "flatnav/maps/detail/zeroed_array.hpp"

namespace flatnav {
void squared_distance_transform_1d(const std::int64_t* f, int n, std::int64_t* d, int* v, std::int64_t* z_num,
                                   std::int64_t* z_den) {
  // Lower envelope of the parabolas (q - p)^2 + f(p) (Felzenszwalb & Huttenlocher 2012), in integers:
  // breakpoint k is the fraction z_num[k] / z_den[k] (z_den > 0), compared by cross-multiplying, so
  // that no division is made and every comparison is exact. Breakpoint 0 lies below every other (the
  // first parabola is never dropped), and while the envelope is built d[k] holds parabola k's f(p) + p^2.
  constexpr std::int64_t kBelowAll = -((std::int64_t{1} << 41) + 1);  // f(p) + p^2 <= 2^41
  v[0] = 0, d[0] = f[0], z_num[0] = kBelowAll, z_den[0] = 1;
  int k = 0;
  for (int q = 1; q < n; ++q) {
    const std::int64_t hq = f[q] + std::int64_t(q) * q;
    std::int64_t num = 0, den = 1;
    for (;; --k) {  // drop the parabolas that the new one hides
      num = hq - d[k], den = 2 * std::int64_t(q - v[k]);
      if (num * z_den[k] > z_num[k] * den) break;
    }
    ++k;
    v[k] = q, d[k] = hq, z_num[k] = num, z_den[k] = den;
  }
  const int last = k;
  k = 0;
  for (int q = 0; q < n; ++q) {
    while (k < last && z_num[k + 1] < std::int64_t(q) * z_den[k + 1]) ++k;
    const std::int64_t dq = q - v[k];
    d[q] = dq * dq + f[v[k]];
  }
}

namespace {

constexpr int kRowsPerThread = 256;  // fewer rows a thread would not repay starting it
/// Squared cell distances below this are looked up (a square root is most of a cell's cost): 64
/// cells, most of a map's cells, in 16 KiB.
constexpr std::size_t kTabledSquares = 4096;

/// The most a column distance holds, in cells. The cap loses nothing: a grid of at most kMaxGridCells
/// has every cell within sqrt(kMaxGridCells) / 2 + 1 cells of the ring around it, far fewer, so a
/// column term of the cap or more is never a cell's nearest.
constexpr int kColumnCap = 0xffff;
static_assert(kColumnCap > 1 + 0.5 * 1e4 && kMaxGridCells <= 1e8);
// The padded rows' stretches meet squared_distance_transform_1d's precondition: at most 2^20 cells,
// and f = g^2 <= 2^32.
static_assert(kMaxGridSide + 2 <= double(1 << 20));

/// One more cell than `d`, at most the cap.
std::uint16_t one_farther(int d) { return static_cast<std::uint16_t>(std::min(d + 1, kColumnCap)); }

/// The bits of a cell's value that make it block: Cell values are 0, 1 and 2, so a cell blocks when
/// its value has one of them (a test without branches, that vectorizes).
std::uint8_t blocking_bits(bool unknown_is_obstacle) {
  static_assert(int(Cell::kFree) == 0 && int(Cell::kOccupied) == 1 && int(Cell::kUnknown) == 2);
  return unknown_is_obstacle ? 3 : 1;
}

/// One row of the downward sweep: 0 on a blocking cell, else one more than the row above.
void sweep_down(const Cell* __restrict cells, const std::uint16_t* __restrict above, std::uint16_t* __restrict row,
                int width, std::uint8_t blocking) {
  for (int ix = 0; ix < width; ++ix)
    row[ix] = (static_cast<std::uint8_t>(cells[ix]) & blocking) != 0 ? std::uint16_t{0} : one_farther(above[ix]);
}

/// One row of the upward sweep: at most one more than the row below.
void sweep_up(const std::uint16_t* __restrict below, std::uint16_t* __restrict row, int width) {
  for (int ix = 0; ix < width; ++ix) row[ix] = std::min(row[ix], one_farther(below[ix]));
}

/// Phase one of the exact transform (Meijster et al. 2000): each cell's distance, in cells, to the
/// nearest blocking cell in its own column of the padded grid (a blocking ring around the map), by
/// one sweep down and one up over whole rows: contiguous and vectorizable, unlike a column at a time.
detail::ZeroedArray<std::uint16_t> column_distances(const OccupancyGrid& grid, bool unknown_is_obstacle) {
  const int w = grid.width + 2, h = grid.height + 2;
  detail::ZeroedArray<std::uint16_t> g(std::size_t(w) * h, detail::Pages::kHuge);  // the ring stays 0
  const std::uint8_t blocking = blocking_bits(unknown_is_obstacle);
  for (int iy = 1; iy < h - 1; ++iy)
    sweep_down(&grid.cells[std::size_t(iy - 1) * grid.width], &g[std::size_t(iy - 1) * w + 1],
               &g[std::size_t(iy) * w + 1], grid.width, blocking);
  for (int iy = h - 2; iy >= 1; --iy)  // the last row, the ring, is 0
    sweep_up(&g[std::size_t(iy + 1) * w + 1], &g[std::size_t(iy) * w + 1], grid.width);
  return g;
}

}  // namespace

ClearanceField::ClearanceField(const OccupancyGrid& grid, bool unknown_is_obstacle, int threads)
    : width_(grid.width),
      height_(grid.height),
      origin_x_m_(grid.origin_x_m),
      origin_y_m_(grid.origin_y_m),
      unknown_is_obstacle_(unknown_is_obstacle),
      columns_(column_distances(grid, unknown_is_obstacle)),
      row_max_m_(std::size_t(std::max(0, grid.height)), 0.0f),
      distance_m_(std::size_t(width_) * height_, detail::Pages::kHuge),
      blocked_left_(distance_m_.size(), detail::Pages::kHuge),
      blocked_right_(distance_m_.size(), detail::Pages::kHuge) {
  set_resolution(grid.resolution_m);
  // Rows in bands, one per thread: each row's cells and maximum are its own.
  const auto band = [this](int first, int last) {
    RowScratch scratch(width_ + 2, resolution_m_, kTabledSquares);
    for (int iy = first; iy < last; ++iy) compute_row(iy, scratch);
  };
  const int bands = std::clamp(threads, 1, std::max(1, height_ / kRowsPerThread));
  std::vector<std::thread> helpers;
  for (int b = 1; b < bands; ++b) helpers.emplace_back(band, height_ * b / bands, height_ * (b + 1) / bands);
  band(0, height_ / bands);
  for (std::thread& helper : helpers) helper.join();
  max_clearance_m_ = row_max_m_.empty() ? 0.0 : *std::max_element(row_max_m_.begin(), row_max_m_.end());
}

ClearanceField::RowScratch::RowScratch(int padded_width, double resolution_m, std::size_t tabled_squares)
    : f(std::size_t(padded_width)),
      d(std::size_t(padded_width)),
      z_num(std::size_t(padded_width)),
      z_den(std::size_t(padded_width)),
      v(std::size_t(padded_width)),
      resolution_m(resolution_m),
      metres_of_squared(tabled_squares) {
  for (std::size_t d = 0; d < metres_of_squared.size(); ++d)
    metres_of_squared[d] = static_cast<float>(std::sqrt(double(d)) * resolution_m);
}

ClearanceField ClearanceField::copy() const {
  ClearanceField out;
  out.width_ = width_, out.height_ = height_, out.set_resolution(resolution_m_);
  out.origin_x_m_ = origin_x_m_, out.origin_y_m_ = origin_y_m_;
  out.max_clearance_m_ = max_clearance_m_, out.unknown_is_obstacle_ = unknown_is_obstacle_;
  out.row_max_m_ = row_max_m_;
  out.columns_ = columns_.copy();
  out.distance_m_ = distance_m_.copy();
  out.blocked_left_ = blocked_left_.copy();
  out.blocked_right_ = blocked_right_.copy();
  return out;
}

void ClearanceField::squared_distance_transform(RowScratch& scratch, int n) {
  squared_distance_transform_1d(scratch.f.data(), n, scratch.d.data(), scratch.v.data(), scratch.z_num.data(),
                                scratch.z_den.data());
}

void ClearanceField::compute_row(int iy, RowScratch& scratch) {
  // Phase two: along the row, the lower envelope of the parabolas (x - i)^2 + g(i)^2. A blocking cell
  // b (g = 0) is at least as near as any cell i beyond it, for every x on its own side: (x - b)^2 <=
  // (x - i)^2 + g(i)^2. So the stretch between two consecutive blocking cells of the padded row (the
  // ring ends it) is transformed on its own, a blocking cell is 0 without one, and the stretch's ends
  // are also the row index's nearest blocking cells.
  const int w = width_ + 2;
  const std::uint16_t* column = &columns_[std::size_t(iy + 1) * w];
  const std::size_t row = std::size_t(iy) * width_;
  float* out = &distance_m_[row];
  std::uint8_t* left = &blocked_left_[row];
  std::uint8_t* right = &blocked_right_[row];
  std::int64_t row_max = 0;      // of the squared cell distances: one square root per row for the maximum
  for (int a = 0; a < w - 1;) {  // a: a blocking column of the padded row; map column ix is padded ix + 1
    int b = a + 1;
    while (column[b] != 0) ++b;  // the ring's column ends the row
    if (b - a > 1) {
      const int n = b - a + 1;
      for (int i = 0; i < n; ++i) scratch.f[std::size_t(i)] = std::int64_t(column[a + i]) * column[a + i];
      squared_distance_transform(scratch, n);
      for (int i = 1; i < n - 1; ++i) {
        const std::int64_t d = scratch.d[std::size_t(i)];
        out[a + i - 1] = scratch.metres(d);
        row_max = std::max(row_max, d);
      }
      const auto far = [](int cells) { return static_cast<std::uint8_t>(std::min(cells, int(kFarBlockedCell))); };
      for (int i = 1; i < n - 1; ++i) left[a + i - 1] = a == 0 ? kNoBlockedCell : far(i);
      for (int i = 1; i < n - 1; ++i) right[a + i - 1] = b == w - 1 ? kNoBlockedCell : far(n - 1 - i);
    }
    if (b < w - 1) out[b - 1] = 0.0f, left[b - 1] = right[b - 1] = 0;
    a = b;
  }
  row_max_m_[std::size_t(iy)] = static_cast<float>(std::sqrt(double(row_max)) * resolution_m_);
}

void ClearanceField::recompute_column(const OccupancyGrid& grid, int ix, std::vector<ColumnSpan>& changed_rows) {
  const int w = width_ + 2, h = height_ + 2, column = ix + 1;
  std::uint16_t* g = &columns_[std::size_t(column)];
  const auto at = [&](int iy) -> std::uint16_t& { return g[std::size_t(iy) * w]; };
  // Down, then up, as column_distances does; the old values are compared on the way up.
  std::vector<int> down(std::size_t(h), 0);
  for (int iy = 1; iy < h - 1; ++iy)
    down[std::size_t(iy)] = blocks(grid.at(ix, iy - 1), unknown_is_obstacle_) ? 0 : down[std::size_t(iy - 1)] + 1;
  int below = 0;  // the ring
  for (int iy = h - 2; iy >= 1; --iy) {
    const int value = std::min({down[std::size_t(iy)], below + 1, kColumnCap});
    if (value != at(iy)) {
      at(iy) = static_cast<std::uint16_t>(value);
      ColumnSpan& span = changed_rows[std::size_t(iy - 1)];
      span.first = std::min(span.first, ix), span.last = std::max(span.last, ix);
    }
    below = value;
  }
}

bool ClearanceField::update_row_window(int iy, const ColumnSpan& changed, RowScratch& scratch) {
  // A cell farther from the changed columns than from its old nearest blocking cell keeps its
  // distance: that blocking cell lies outside the changed columns, and every changed column is
  // farther. So only [first, last] of the cells can change; the window adds, on either side, as much
  // as the largest old distance among them (and two cells), and each result is checked to lie within it.
  const float* old = &distance_m_[std::size_t(iy) * width_];
  const double cells_per_m = 1.0 / resolution_m_, slack = 1e-3;
  int first = changed.first, last = changed.last;
  for (int ix = 0; ix < changed.first; ++ix)
    if (changed.first - ix <= old[ix] * cells_per_m + slack) {
      first = ix;
      break;
    }
  for (int ix = width_ - 1; ix > changed.last; --ix)
    if (ix - changed.last <= old[ix] * cells_per_m + slack) {
      last = ix;
      break;
    }
  const float reach_m = *std::max_element(old + first, old + last + 1);
  const int spare = static_cast<int>(std::ceil(reach_m * cells_per_m)) + 2;
  const int a = std::max(0, first - spare), b = std::min(width_ - 1, last + spare);
  if (2 * (b - a + 1) > width_) return false;  // most of the row: the whole row costs no more
  // The window's columns in the padded grid, with the ring's column where it reaches the map's edge.
  const int p0 = a == 0 ? 0 : a + 1, p1 = b == width_ - 1 ? width_ + 1 : b + 1, n = p1 - p0 + 1;
  const std::uint16_t* column = &columns_[std::size_t(iy + 1) * (width_ + 2)];
  for (int i = 0; i < n; ++i) scratch.f[std::size_t(i)] = std::int64_t(column[p0 + i]) * column[p0 + i];
  squared_distance_transform(scratch, n);
  // A cell whose window distance reaches past the window's edge may be nearer something beyond it.
  for (int ix = first; ix <= last; ++ix) {
    const auto d_squared = double(scratch.d[std::size_t(ix + 1 - p0)]);
    const double left = a == 0 ? INFINITY : ix - a + 1, right = b == width_ - 1 ? INFINITY : b - ix + 1;
    if (d_squared > left * left || d_squared > right * right) return false;
  }
  float* out = &distance_m_[std::size_t(iy) * width_];
  for (int ix = first; ix <= last; ++ix) out[ix] = scratch.metres(scratch.d[std::size_t(ix + 1 - p0)]);
  row_max_m_[std::size_t(iy)] = *std::max_element(out, out + width_);
  return true;
}

int ClearanceField::update(const OccupancyGrid& grid, const std::vector<CellIndex>& changed) {
  std::vector<std::uint8_t> column_done(std::size_t(width_), 0), blocking_changed(std::size_t(height_), 0);
  std::vector<ColumnSpan> changed_rows(static_cast<std::size_t>(height_));
  for (const CellIndex& cell : changed) {
    if (cell.ix < 0 || cell.iy < 0 || cell.ix >= width_ || cell.iy >= height_) continue;
    blocking_changed[std::size_t(cell.iy)] = 1;
    if (std::exchange(column_done[std::size_t(cell.ix)], std::uint8_t{1})) continue;
    recompute_column(grid, cell.ix, changed_rows);
  }
  RowScratch scratch(width_ + 2, resolution_m_, 0);  // an update's few rows: fewer square roots than a table
  int rows = 0;
  for (int iy = 0; iy < height_; ++iy) {
    const ColumnSpan& span = changed_rows[std::size_t(iy)];
    if (span.first > span.last) continue;
    if (!update_row_window(iy, span, scratch)) compute_row(iy, scratch);
    ++rows;
  }
  // The row index changes only where a cell's blocking did.
  for (int iy = 0; iy < height_; ++iy)
    if (blocking_changed[std::size_t(iy)]) index_row(iy);
  if (rows > 0) max_clearance_m_ = *std::max_element(row_max_m_.begin(), row_max_m_.end());
  return rows;
}

void ClearanceField::index_row(int iy) {
  // From the index of the last blocking cell seen (a select, not a branch: the loop runs at memory
  // speed), the run to it, capped at kFarBlockedCell.
  const std::size_t row = std::size_t(iy) * width_;
  const float* distance = &distance_m_[row];
  std::uint8_t* left = &blocked_left_[row];
  std::uint8_t* right = &blocked_right_[row];
  constexpr long kFar = kFarBlockedCell;
  long last = -1;
  for (long ix = 0; ix < width_; ++ix) {
    last = distance[ix] == 0.0f ? ix : last;
    left[ix] = last < 0 ? kNoBlockedCell : std::uint8_t(std::min(ix - last, kFar));
  }
  last = -1;
  for (long ix = width_ - 1; ix >= 0; --ix) {
    last = distance[ix] == 0.0f ? ix : last;
    right[ix] = last < 0 ? kNoBlockedCell : std::uint8_t(std::min(last - ix, kFar));
  }
}

double ClearanceField::clearance_m(double x_m, double y_m, double search_m) const {
  const double bound = clearance_lower_bound_m(x_m, y_m);
  if (bound >= search_m) return bound;
  const double fx = (x_m - origin_x_m_) * per_cell_, fy = (y_m - origin_y_m_) * per_cell_;
  if (!(fx >= 0.0 && fy >= 0.0 && fx < width_ && fy < height_)) return 0.0;
  // The outside of the map blocks: the distance to the map's boundary. The cell's upper bound caps
  // the search from the start, so that rows farther than it are never read.
  const double best = std::min(
      {std::min({fx, width_ - fx, fy, height_ - fy}) * resolution_m_, clearance_upper_bound_m(x_m, y_m), search_m});
  double best_squared = best * best / (resolution_m_ * resolution_m_);  // in cells^2
  // Every blocking square within search_m of the point lies in these rows.
  const double reach = search_m / resolution_m_;
  const int y0 = std::max(0, static_cast<int>(std::floor(fy - reach))),
            y1 = std::min(height_ - 1, static_cast<int>(fy + reach));
  // In one row the nearest blocking square is the nearest blocking cell on either side of the point's
  // column (or the point's own cell): two candidates a row, not a scan of the row.
  const int column = std::min(width_ - 1, static_cast<int>(fx)), row = std::min(height_ - 1, static_cast<int>(fy));
  const auto squared_to = [&](int ix, double dy) {
    const double dx = std::max({ix - fx, 0.0, fx - (ix + 1)});
    return dx * dx + dy * dy;
  };
  // Past kFarBlockedCell the index says only "at least that far": the row's cells from there on, in
  // turn, while they could still be nearer than the best (`step` -1 leftwards, +1 rightwards).
  const auto scan_far = [&](std::size_t row_start, int from, int step, double dy) {
    for (int ix = from; ix >= 0 && ix < width_ && squared_to(ix, dy) < best_squared; ix += step) {
      if (distance_m_[row_start + std::size_t(ix)] != 0.0f) continue;
      best_squared = squared_to(ix, dy);
      return;
    }
  };
  auto consider_row = [&](int iy, double dy) {
    const std::size_t row_start = std::size_t(iy) * width_, at = row_start + column;
    const std::uint8_t left = blocked_left_[at], right = blocked_right_[at];
    if (left < kFarBlockedCell) best_squared = std::min(best_squared, squared_to(column - left, dy));
    if (left == kFarBlockedCell) scan_far(row_start, column - kFarBlockedCell, -1, dy);
    if (right < kFarBlockedCell) best_squared = std::min(best_squared, squared_to(column + right, dy));
    if (right == kFarBlockedCell) scan_far(row_start, column + kFarBlockedCell, +1, dy);
  };
  // Rows outward from the point's own: the search ends at the first row farther than the best so far.
  consider_row(row, 0.0);
  for (int k = 1;; ++k) {
    const double dy_up = (row + k) - fy, dy_down = fy - (row - k + 1);
    const bool up = row + k <= y1 && dy_up * dy_up < best_squared;
    const bool down = row - k >= y0 && dy_down * dy_down < best_squared;
    if (!up && !down) break;
    if (up) consider_row(row + k, dy_up);
    if (down) consider_row(row - k, dy_down);
  }
  // Nothing found within search_m says only that the truth is at least search_m.
  return std::max(bound, std::min(std::sqrt(best_squared) * resolution_m_, search_m));
}

bool line_keeps_clearance(const ClearanceField& field, const std::array<double, 2>& a, const std::array<double, 2>& b,
                          double clearance_m) {
  const double search = clearance_m + field.resolution_m();
  const double length = std::hypot(b[0] - a[0], b[1] - a[1]);
  const int steps = std::max(1, static_cast<int>(std::ceil(length / (0.5 * field.resolution_m()))));
  const double step_m = length / steps;
  for (int i = 0; i <= steps;) {
    const double t = double(i) / steps, x = a[0] + t * (b[0] - a[0]), y = a[1] + t * (b[1] - a[1]);
    // The cheap lower bound where it settles the sample, the exact clearance where it cannot.
    double here = field.clearance_lower_bound_m(x, y);
    if (here < clearance_m) {
      here = field.clearance_m(x, y, search);
      if (here < clearance_m - 1e-9) return false;
    }
    // The clearance changes no faster than the distance moved: every sample within here - clearance_m
    // of this one keeps clearance_m, and is passed over.
    const double passed = step_m > 0.0 ? std::floor((here - clearance_m) / step_m) : 0.0;
    i += passed >= 1.0 ? static_cast<int>(std::min(passed, double(steps))) : 1;
  }
  return true;
}

}  // namespace flatnav
