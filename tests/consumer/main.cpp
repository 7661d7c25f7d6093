// Solves a rest-to-rest segment with an installed flatnav and checks its end.
#include <cmath>
#include <cstdio>

#include <flatnav/planner/lattice_planner.hpp>
#include <flatnav/primitives/time_scaling.hpp>

int main() {
  const flatnav::FlatConstants k = flatnav::flat_constants(flatnav::RobotModel{});
  const flatnav::KeyframeAxis rest{0.0, 0.0, 0.0, 0.0, 0.0}, there{1.0, 0.0, 0.0, 0.0, 0.0};
  const auto r = flatnav::stretch_to_lean_limit(k, flatnav::planar_problem({0.0, {rest, rest}}, {2.0, {there, rest}}),
                                                2.0, 0.0873);
  const double x = flatnav::from_flat(k, r.segment.x.jet(r.segment.duration_s())).x_m;
  std::printf("consumer: %s, ends at x = %.6f m after %.3f s\n", flatnav::to_string(r.status).data(), x,
              r.segment.duration_s());
  return r.status == flatnav::SolveStatus::kOk && std::abs(x - 1.0) < 1e-9 ? 0 : 1;
}
