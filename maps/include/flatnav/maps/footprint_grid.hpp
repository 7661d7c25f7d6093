#pragma once
// Where a round footprint fits, cell by cell, and how far it is from there to a
// goal. FootprintGrid marks the cells of a map whose centre the footprint
// clears (exactly, with the clearance field's exact query) and labels their
// 8-connected components; it is built once per map and footprint. GoalDistance
// is the grid distance to one goal over those cells, computed lazily: a
// backward A* from the goal toward the start, resumed whenever a cell that is
// not settled yet is asked for (reverse resumable A*, Silver 2005), and turned
// toward that cell, so a query pays only for the cells its forward search
// actually asks about.

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "flatnav/maps/clearance.hpp"
#include "flatnav/maps/detail/radix_heap.hpp"
#include "flatnav/maps/detail/zeroed_array.hpp"
#include "flatnav/primitives/deadline.hpp"

namespace flatnav {

namespace detail {
struct MapCacheAccess;  // the map cache (io/map_cache.hpp) writes these arrays and maps them back
}  // namespace detail

class FootprintGrid {
 public:
  /// Free cells: the footprint at the centre clears every blocking cell by more than margin_m. Moves:
  /// 8-connected between free cells, diagonally only past two free side cells.
  FootprintGrid(const ClearanceField& field, double radius_m, double margin_m = 1e-3);

  /// The same world in blocks of block x block cells: a block is free when any of its cells is, and a
  /// move joins two blocks when a move of this grid joins cells of theirs. Optimistic: every path
  /// here is a path there, so its distances are lower bounds up to a block or two.
  [[nodiscard]] FootprintGrid coarsened(int block) const;

  [[nodiscard]] int width() const { return width_; }
  [[nodiscard]] int height() const { return height_; }
  [[nodiscard]] double resolution_m() const { return resolution_m_; }
  [[nodiscard]] double radius_m() const { return radius_m_; }
  [[nodiscard]] bool contains(int ix, int iy) const { return ix >= 0 && iy >= 0 && ix < width_ && iy < height_; }
  [[nodiscard]] bool free(int ix, int iy) const { return contains(ix, iy) && labels_[index(ix, iy)] != 0; }
  /// Component label of a free cell (1, 2, ...); 0 for a blocked cell or one off the map.
  [[nodiscard]] int component(int ix, int iy) const { return contains(ix, iy) ? labels_[index(ix, iy)] : 0; }
  [[nodiscard]] std::array<double, 2> center_m(int ix, int iy) const {
    return {origin_x_m_ + (ix + 0.5) * resolution_m_, origin_y_m_ + (iy + 0.5) * resolution_m_};
  }
  [[nodiscard]] CellIndex cell_of(double x_m, double y_m) const;
  /// The free cell whose centre is nearest the point, within two cells; nullopt when there is none.
  /// (A point the footprint clears can lie in a blocked cell: the cell's centre is up to half a
  /// diagonal nearer the wall.)
  [[nodiscard]] std::optional<CellIndex> free_cell_near(double x_m, double y_m) const;
  /// The component of free_cell_near(point); 0 when there is none.
  [[nodiscard]] int component_near(double x_m, double y_m) const;
  [[nodiscard]] std::size_t index(int ix, int iy) const { return std::size_t(iy) * width_ + ix; }
  /// Bit d set: the move in direction d (see kGridDx/kGridDy) from this free cell is allowed.
  [[nodiscard]] std::uint8_t moves(std::size_t cell) const { return moves_[cell]; }

 private:
  friend struct detail::MapCacheAccess;
  FootprintGrid() = default;
  /// One row's moves and initial labels from its open cells (0 or 1, in a frame one cell wider) and
  /// the rows above and below.
  void write_moves(const std::uint8_t* row, const std::uint8_t* above, const std::uint8_t* below, std::uint8_t* moves,
                   std::int32_t* labels) const;
  void label_components();

  int width_ = 0, height_ = 0;
  double resolution_m_ = 0.0, origin_x_m_ = 0.0, origin_y_m_ = 0.0, radius_m_ = 0.0;
  // Fresh zero pages (0: blocked, no moves), in huge pages where large: written once per map.
  detail::ZeroedArray<std::int32_t> labels_;
  detail::ZeroedArray<std::uint8_t> moves_;
};

/// The eight moves of the grids: the four sides first, then the diagonals.
inline constexpr int kGridDx[8] = {1, -1, 0, 0, 1, 1, -1, -1};
inline constexpr int kGridDy[8] = {0, 0, 1, -1, 1, -1, 1, -1};

/// A cost on cells near obstacles, like Nav2's inflation layer: a step into a cell whose footprint
/// clearance c (beyond the footprint) is under margin_m costs its length x (1 + weight x (margin_m -
/// c) / margin_m). Paths then keep off walls where there is room, and still pass where there is not.
struct ClearanceCost {
  const ClearanceField* field = nullptr;  ///< Null: no cost (plain distances).
  double margin_m = 0.3;
  double weight = 1.0;
  /// Weighted A*, with or without the cost: the path is a guide, within this factor of the least
  /// cost, found settling far fewer cells (the distance heuristic knows nothing of the cost, and a
  /// guide's coarse cells may see passages the fine grid has not). Distances are then not exact.
  double heuristic_weight = 1.0;
  /// Added to each cell centre's clearance before it is charged: half the cell's diagonal makes the
  /// cost a lower bound for any point of the cell (a heuristic's use).
  double cell_slack_m = 0.0;
};

/// The octile distance (8-connected, diagonal steps sqrt(2) cells, no corner cutting) from cells of
/// a FootprintGrid to one goal point, settled on demand, optionally with a clearance cost (then a
/// cost in metres, never below the distance). Not thread-safe: one per thread. A search that passes
/// its deadline stops where it is (the cells it did not reach read as unreachable, and expired()
/// says so); it resumes from there under a later deadline. One GoalDistance serves query after
/// query: restart() clears only the cells the last search touched, and a later query to the same
/// goal can keep every distance settled so far (they are exact whatever start focused them).
class GoalDistance {
 public:
  /// A workspace for the grid, with no goal yet (every distance reads as unreachable). Its arrays are
  /// allocated here: as lazy zero pages that cost nothing until a search touches them, or prefaulted
  /// (about 12 bytes a cell, zeroed here) so that no later search takes a page fault.
  explicit GoalDistance(const FootprintGrid& grid, detail::Pages pages = detail::Pages::kLazy);
  /// `toward_m` focuses the search (usually the start): cells between it and the goal settle first;
  /// a cell asked for later that is not settled yet, away from the focus, becomes the focus. A guide
  /// (the distance to toward_m on a coarser grid) focuses it much more narrowly, and for good.
  GoalDistance(const FootprintGrid& grid, const std::array<double, 2>& goal_m, const std::array<double, 2>& toward_m,
               GoalDistance* guide = nullptr, const ClearanceCost& cost = {}, const Deadline& deadline = {});
  GoalDistance(const GoalDistance&) = delete;
  GoalDistance& operator=(const GoalDistance&) = delete;

  /// A new search, as the second constructor starts it, in this workspace (no allocation once the
  /// workspace has held a search as large).
  void restart(const std::array<double, 2>& goal_m, const std::array<double, 2>& toward_m,
               GoalDistance* guide = nullptr, const ClearanceCost& cost = {}, const Deadline& deadline = {});
  /// Computes the cost's step factor of every free cell now, before any search (a search otherwise
  /// computes each the first time it steps into the cell; either way they stay while later searches
  /// use the same cost).
  void prefill_step_factors(const ClearanceCost& cost);
  /// Whether this search is the one to that goal with that cost (so a query may keep it).
  [[nodiscard]] bool searches(const std::array<double, 2>& goal_m, const ClearanceCost& cost) const;

  /// The deadline for the settling from now on (it clears expired()).
  void set_deadline(const Deadline& deadline) { deadline_ = deadline, expired_ = false; }
  /// The deadline passed while cells were being settled: distances asked since may read as unreachable.
  [[nodiscard]] bool expired() const { return expired_; }

  /// Distance (m) from a free cell's centre to the goal over free cells; infinity when none exists.
  [[nodiscard]] double cell_distance_m(CellIndex cell);
  /// The distance from a point: through the free cells near it; infinity when none reaches the goal.
  [[nodiscard]] double distance_m(double x_m, double y_m);
  /// distance_m(x, y) when the search has settled its cell already; nullopt when it has not (then it
  /// settles nothing) or there is no free cell near the point.
  [[nodiscard]] std::optional<double> settled_distance_m(double x_m, double y_m) const;
  /// The cell centres from the free cell near a point to the goal's cell, then the goal itself;
  /// empty when the goal cannot be reached.
  [[nodiscard]] std::vector<std::array<double, 2>> path_from(double x_m, double y_m);
  [[nodiscard]] long settled_cells() const { return settled_count_; }

 private:
  /// Opens cell (ix, iy), index `cell`, at distance g (cells): ordered by f in thousandths of a
  /// cell, so that near-ties are ties; among ties, the last opened first: among the many equally
  /// short octile paths, one is followed to the end instead of all being widened together.
  void push(std::size_t cell, int ix, int iy, float g);
  /// An open cell's priority: f in thousandths of a cell, rounded.
  [[nodiscard]] static std::uint64_t milli(float f);
  /// The goal's cells (or the free ones around it) opened at their distance to the goal point.
  void seed_goal();
  void settle_until(std::size_t cell);
  /// Focuses the search on a cell it has not settled yet, away from the focus: its open cells are
  /// ordered anew by their bound toward it. The distances stay exact (every bound is consistent: a
  /// cell is settled at its distance whatever the focus), and a far cell is settled without first
  /// settling everything as near the old focus.
  void refocus(std::size_t target);
  /// Settles the open cell nearest the goal by its bound toward the focus, and opens its neighbours.
  void settle_top();
  /// A lower bound (in cells) on the distance from cell (ix, iy) to the focus.
  [[nodiscard]] float heuristic_cells(int ix, int iy) const;
  /// The distance (m) from a point through a free cell's centre, the cell's own being cell_m.
  [[nodiscard]] double via_centre_m(CellIndex cell, double x_m, double y_m, double cell_m) const;
  /// The search's heuristic weight under `cost`: at least 1 (plain A*).
  [[nodiscard]] static float weight_of(const ClearanceCost& cost);
  /// Whether the cost adds anything (a field, a positive margin and weight).
  [[nodiscard]] static bool charges(const ClearanceCost& cost);
  /// 1 + the clearance cost's factor for stepping into the cell (1 without a cost), computed once.
  [[nodiscard]] float step_factor(std::size_t cell);
  /// step_factor's first computation of a cell's factor.
  float compute_step_factor(std::size_t cell);
  /// Makes step_factor_ hold `cost`'s factors (clearing another cost's).
  void use_cost(const ClearanceCost& cost);
  [[nodiscard]] static bool same_cost(const ClearanceCost& a, const ClearanceCost& b);

  const FootprintGrid& grid_;
  GoalDistance* guide_ = nullptr;
  double guide_slack_m_ = 0.0;
  std::array<double, 2> goal_m_{};
  CellIndex focus_{};
  bool has_goal_ = false;
  [[nodiscard]] bool reached(std::size_t cell) const { return cells_[cell].mark >> 1 == epoch_; }
  [[nodiscard]] bool settled(std::size_t cell) const { return cells_[cell].mark == 2 * epoch_ + 1; }

  // The arrays are zeroed pages, so the pages a query never touches cost nothing.
  // A cell's search state, together: a relaxation reads both.
  struct CellSearch {
    float distance;      // in cells, where reached
    std::uint32_t mark;  // 2 x epoch: reached by this search; 2 x epoch + 1: settled
  };
  detail::ZeroedArray<CellSearch> cells_;
  detail::Pages pages_ = detail::Pages::kLazy;
  static constexpr std::uint32_t kLastEpoch = (std::uint32_t{1} << 31) - 2;
  std::uint32_t epoch_ = 0;                 // the search's; 0: none yet (marks start at 0)
  ClearanceCost cost_;                      // field null: no cost
  float heuristic_weight_ = 1.0f;           // > 1: weighted A* (a guide path, not a distance)
  detail::ZeroedArray<float> step_factor_;  // 0: not computed yet (only with a cost)
  ClearanceCost factored_cost_;             // the cost step_factor_ holds
  std::vector<std::int32_t> factored_;      // the cells whose step_factor_ is computed
  detail::RadixHeap<std::int32_t> open_;    // open cells (a cell again for each better distance)
  long settled_count_ = 0;
  Deadline deadline_;
  bool expired_ = false;
  long pops_ = 0;  // of the open list, over every settle: the clock is read every few
};

}  // namespace flatnav
