#include "flatnav/io/log_csv.hpp"

namespace flatnav {

void write_simulation_log_csv(std::FILE* out, const std::vector<LogRow>& log) {
  std::fprintf(out, "%s\n", kSimulationLogHeader);
  for (const LogRow& r : log) {
    std::fprintf(out, "%.6f,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%d,%.9g,%.9g,%d\n", r.t_s,
                 r.x.x_m, r.y.x_m, r.x.v_mps, r.y.v_mps, r.x.lean_rad, r.y.lean_rad, r.ref_x_m, r.ref_y_m,
                 r.torque_x_nm, r.torque_y_nm, r.x.lean_rate_radps, r.y.lean_rate_radps, r.recovering ? 1 : 0,
                 r.ref_lean_x_rad, r.ref_lean_y_rad, r.lean_saturated ? 1 : 0);
  }
}

}  // namespace flatnav
