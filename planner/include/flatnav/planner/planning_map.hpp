#pragma once
// The planner's per-map state, built once for every query on a map and
// footprint (as OMPL's SpaceInformation is): the clearance field, the
// footprint grid and its coarse version.

#include <string>
#include <utility>

#include "flatnav/maps/clearance.hpp"
#include "flatnav/maps/footprint_grid.hpp"
#include "flatnav/primitives/segment.hpp"

namespace flatnav {

/// What the planner precomputes per map and footprint, once, for every query on it: the clearance
/// field and the footprint grid (the cells whose centre the footprint clears, and their components:
/// a goal in another component than the start is unreachable; grid paths run over these cells), and
/// its coarse version for the heuristic.
class PlanningMap {
 public:
  PlanningMap(const ClearanceField& field, double footprint_radius_m);
  /// From grids built before (a map cache's): `grid` and `coarse` must be what the constructor above
  /// builds for this field and radius.
  PlanningMap(const ClearanceField& field, double footprint_radius_m, FootprintGrid grid, FootprintGrid coarse)
      : field_(&field), radius_m_(footprint_radius_m), grid_(std::move(grid)), coarse_(std::move(coarse)) {}

  [[nodiscard]] const ClearanceField& field() const { return *field_; }
  [[nodiscard]] double footprint_radius_m() const { return radius_m_; }
  [[nodiscard]] const FootprintGrid& footprint() const { return grid_; }
  /// The footprint grid in blocks of about 0.2 m, optimistic: the heuristic's grid (a lazy search
  /// over it settles a sixteenth of the cells the fine one would).
  [[nodiscard]] const FootprintGrid& coarse_footprint() const { return coarse_; }
  /// Component label of the footprint grid near a point; 0: the footprint fits nowhere near it.
  [[nodiscard]] int component(double x_m, double y_m) const { return grid_.component_near(x_m, y_m); }

 private:
  const ClearanceField* field_;
  double radius_m_;
  FootprintGrid grid_;
  FootprintGrid coarse_;
};

/// The most lattice cells (of a primitive library's resolution) a map may span: the lattice search
/// and the chains built from its keyframes are sized by the map's extent over that resolution,
/// whatever the map's own cell size.
inline constexpr double kMaxLatticeCells = 4e8;

/// Why the planner cannot take this map with a lattice of `lattice_resolution_m` (it has more than
/// kMaxGridCells cells, or spans more than kMaxLatticeCells of the lattice's); empty when it can.
[[nodiscard]] std::string extent_problem(const OccupancyGrid& grid, double lattice_resolution_m);

/// True when the segment's continuous check keeps the map's footprint clear of the map.
[[nodiscard]] bool collision_free(const FlatConstants& k, const PlanningMap& map, const PlanarSegment& segment);

}  // namespace flatnav
