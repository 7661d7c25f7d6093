#pragma once
// The lattice planner behind OMPL's interface (an ompl::base::Planner), so a
// robot stack can swap it with OMPL's planners and run ompl::tools::Benchmark;
// and the OMPL pieces flatnav's keyframe source (ompl_keyframes.hpp) uses: the
// plane for the footprint and the continuous straight-line motion validator.

#include <memory>
#include <optional>
#include <string>

#include <ompl/base/MotionValidator.h>
#include <ompl/base/Planner.h>
#include <ompl/base/SpaceInformation.h>

#include "flatnav/planner/lattice_planner.hpp"
#include "flatnav/planner/ompl_keyframes.hpp"

namespace flatnav {

/// The plane for the footprint on a map: an OMPL R^2 space over the map's extent, states valid where
/// the footprint clears every obstacle, motions checked continuously along the straight line.
/// `margin_m` is added to the footprint radius.
[[nodiscard]] ompl::base::SpaceInformationPtr make_plane_space(const PlanningMap& map, double margin_m = 0.0);

/// Straight-line motion validity by the clearance field: steps of (clearance - radius), so no obstacle
/// can hide between two checks.
class ClearanceMotionValidator : public ompl::base::MotionValidator {
 public:
  ClearanceMotionValidator(const ompl::base::SpaceInformationPtr& si, const PlanningMap& map, double margin_m = 0.0);
  bool checkMotion(const ompl::base::State* s1, const ompl::base::State* s2) const override;
  bool checkMotion(const ompl::base::State* s1, const ompl::base::State* s2,
                   std::pair<ompl::base::State*, double>& last_valid) const override;

 private:
  /// Fraction of the way from a to b that is free (1: all of it).
  [[nodiscard]] double free_fraction(const double* a, const double* b) const;
  const PlanningMap& map_;
  double radius_m_;
};

/// The lattice planner as an ompl::base::Planner ("FlatnavLattice"). The problem's space must be a
/// 2-D RealVectorStateSpace (x, y in map metres) or SE2 (the yaw is ignored: the ballbot is
/// omnidirectional); start at rest, goal a GoalState (or any goal that can be sampled). The solution
/// path holds the trajectory's positions every `path_step_s`; the trajectory itself, with its
/// timing, lean and velocities, is `last_result().chain`. The search checks the footprint on the
/// planning map; the problem's own checkers then check every state and motion of the solution path,
/// and a plan through a state or motion they reject is no solution (ABORT, last_result() status
/// kRejectedByChecker).
class LatticeOmplPlanner : public ompl::base::Planner {
 public:
  LatticeOmplPlanner(const ompl::base::SpaceInformationPtr& si, const FlatConstants& k, const PlanningMap& map,
                     const PrimitiveLibrary& library, PlannerOptions options = {});

  ompl::base::PlannerStatus solve(const ompl::base::PlannerTerminationCondition& ptc) override;
  void clear() override;

  [[nodiscard]] const PlanResult& last_result() const { return last_; }
  double path_step_s = 0.1;

 private:
  FlatConstants k_;
  const PlanningMap& map_;
  const PrimitiveLibrary& library_;
  PlannerOptions options_;
  PlanResult last_;
};

}  // namespace flatnav
