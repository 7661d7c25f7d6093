#pragma once
// Simulation logs as CSV (SI units, radians):
//   t,x,y,vx,vy,lean_x,lean_y,ref_x,ref_y,tau_x,tau_y,lean_rate_x,lean_rate_y,recovering,ref_lean_x,ref_lean_y,lean_saturated

#include <cstdio>
#include <vector>

#include "flatnav/sim/simulator.hpp"

namespace flatnav {

inline constexpr const char* kSimulationLogHeader =
    "t,x,y,vx,vy,lean_x,lean_y,ref_x,ref_y,tau_x,tau_y,lean_rate_x,lean_rate_y,recovering,ref_lean_x,ref_lean_y,lean_"
    "saturated";

/// Streams the log as CSV, header first.
void write_simulation_log_csv(std::FILE* out, const std::vector<LogRow>& log);

}  // namespace flatnav
