#pragma once
// OMPL on both sides of the planner.
//  - As a keyframe source: an OMPL geometric planner (RRT-Connect, BIT*, PRM*)
//    finds a collision-free polyline for the footprint in the plane; its
//    vertices become the keyframes of the same chain smoothing as the lattice's,
//    with a rest-to-rest chain along the polyline as the fallback. No dynamics in
//    the search: fast in clutter, but the plan is slower than the lattice's.
//  - As an ompl::base::Planner: the lattice planner behind OMPL's interface, so a
//    robot stack can swap it with OMPL's planners and run ompl::tools::Benchmark.

#include <memory>
#include <optional>
#include <string>

#include <ompl/base/MotionValidator.h>
#include <ompl/base/Planner.h>
#include <ompl/base/SpaceInformation.h>

#include "flatnav/planner/lattice_planner.hpp"

namespace flatnav {

enum class OmplKeyframeSource { kRrtConnect, kBitStar, kPrmStar };

/// "rrtconnect", "bitstar", "prmstar" (as in `--planner ompl-...`); nullopt for anything else.
[[nodiscard]] std::optional<OmplKeyframeSource> parse_ompl_source(const std::string& name);

struct OmplPlanOptions {
  OmplKeyframeSource source = OmplKeyframeSource::kRrtConnect;
  double time_budget_ms = 1000.0;  ///< For the OMPL solve (BIT* and PRM* use all of it to improve).
  double simplify_ms = 50.0;       ///< For OMPL's path simplifier (shortcuts) afterwards.
  bool smooth = true;
  bool record_reach = false;       ///< Keep the planner's graph vertices in PlanResult::reach_m.
  /// Extra clearance for the OMPL search: a rest-to-rest move swings the ball back a little before it
  /// goes, so polylines hugging a wall would not survive as trajectories. When that fails, the search
  /// is repeated with none (narrow doors).
  double search_margin_m = 0.05;
};

/// The plane for the footprint on a map: an OMPL R^2 space over the map's extent, states valid where
/// the footprint clears every obstacle, motions checked continuously along the straight line.
/// `margin_m` is added to the footprint radius.
[[nodiscard]] ompl::base::SpaceInformationPtr make_plane_space(const PlanningMap& map, double margin_m = 0.0);

/// From any measured start to a goal state on the map, with keyframes from an OMPL geometric
/// planner. `limits` are the lean and speed limits of the trajectory.
[[nodiscard]] PlanResult plan_with_ompl(const FlatConstants& k, const PlanningMap& map, const ChainLimits& limits,
                                        const AxisState& start_x, const AxisState& start_y, const PlanGoal& goal,
                                        const OmplPlanOptions& options = {});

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
/// timing, lean and velocities, is `last_result().chain`.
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
