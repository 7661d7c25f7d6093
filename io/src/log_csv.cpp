#include "flatnav/io/log_csv.hpp"

#include <charconv>

#include "number_text.hpp"

namespace flatnav {
namespace {

/// One row as printf's "%.6f" (time, by std::to_chars) and "%.9g" (values, by io::write_general)
/// would write it, into one buffer.
class Row {
 public:
  Row& fixed6(double v) {
    separate();
    at_ = std::to_chars(at_, line_ + sizeof line_ - 2, v, std::chars_format::fixed, 6).ptr;
    return *this;
  }
  Row& general9(double v) {
    separate();
    at_ = io::write_general(at_, v, 9);
    return *this;
  }
  Row& flag(bool v) {
    separate();
    *at_++ = v ? '1' : '0';
    return *this;
  }
  void write(std::FILE* out) {
    *at_++ = '\n';
    std::fwrite(line_, 1, static_cast<std::size_t>(at_ - line_), out);
  }

 private:
  void separate() {
    if (at_ != line_) *at_++ = ',';
  }
  char line_[17 * 40];
  char* at_ = line_;
};

}  // namespace

void write_simulation_log_csv(std::FILE* out, const std::vector<LogRow>& log) {
  std::fprintf(out, "%s\n", kSimulationLogHeader);
  for (const LogRow& r : log) {
    Row row;
    row.fixed6(r.t_s);
    for (double v : {r.x.x_m, r.y.x_m, r.x.v_mps, r.y.v_mps, r.x.lean_rad, r.y.lean_rad, r.ref_x_m, r.ref_y_m,
                     r.torque_x_nm, r.torque_y_nm, r.x.lean_rate_radps, r.y.lean_rate_radps})
      row.general9(v);
    row.flag(r.recovering).general9(r.ref_lean_x_rad).general9(r.ref_lean_y_rad).flag(r.lean_saturated).write(out);
  }
}

}  // namespace flatnav
