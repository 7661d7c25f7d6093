#include "flatnav/io/trajectory_csv.hpp"

#include <charconv>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "flatnav/io/output_files.hpp"
#include "number_text.hpp"
#include "yaml_helpers.hpp"

namespace flatnav {
namespace {

constexpr int kColumns = 15;

void write_row(std::FILE* out, const TrajectorySample& s) {
  const double values[kColumns] = {s.t_s,
                                   s.x.x_m,
                                   s.y.x_m,
                                   s.x.v_mps,
                                   s.y.v_mps,
                                   s.x.lean_rad,
                                   s.y.lean_rad,
                                   s.x.lean_rate_radps,
                                   s.y.lean_rate_radps,
                                   s.x.lean_accel_radps2,
                                   s.y.lean_accel_radps2,
                                   s.ball_angle_x_rad,
                                   s.ball_angle_y_rad,
                                   s.torque_x_nm,
                                   s.torque_y_nm};
  // Time with every digit (std::to_chars, exact), so rows stay strictly increasing whatever the
  // clock's offset (t near 1e9 s, epoch-style); the rest to 12 significant digits.
  char line[kColumns * 32];
  char* at = std::to_chars(line, line + 32, values[0], std::chars_format::general, 17).ptr;
  for (int i = 1; i < kColumns; ++i) {
    *at++ = ',';
    at = io::write_general(at, values[i], 12);
  }
  *at++ = '\n';
  std::fwrite(line, 1, static_cast<std::size_t>(at - line), out);
}

TrajectorySample from_row(const double* v) {
  TrajectorySample s;
  s.t_s = v[0];
  s.x = {v[1], v[3], v[5], v[7], v[9]};
  s.y = {v[2], v[4], v[6], v[8], v[10]};
  s.ball_angle_x_rad = v[11];
  s.ball_angle_y_rad = v[12];
  s.torque_x_nm = v[13];
  s.torque_y_nm = v[14];
  return s;
}

}  // namespace

void write_trajectory_csv_header(std::FILE* out) { std::fprintf(out, "%s\n", kTrajectoryCsvHeader); }

void write_trajectory_csv_row(std::FILE* out, const TrajectorySample& sample) { write_row(out, sample); }

void write_trajectory_csv(std::FILE* out, const std::vector<TrajectorySample>& samples) {
  write_trajectory_csv_header(out);
  for (const TrajectorySample& s : samples) write_row(out, s);
}

void write_trajectory_csv(const std::string& path, const std::vector<TrajectorySample>& samples) {
  io::write_atomically(path, [&](std::FILE* out) { write_trajectory_csv(out, samples); });
}

std::vector<TrajectorySample> parse_trajectory_csv(const std::string& text, const std::string& source) {
  std::istringstream in(text);
  std::string line;
  std::getline(in, line);
  if (!line.empty() && line.back() == '\r') line.pop_back();
  if (line != kTrajectoryCsvHeader) throw InputError(source, "not a flatnav trajectory CSV (unexpected header)");
  std::vector<TrajectorySample> samples;
  int line_number = 1;
  while (std::getline(in, line)) {
    ++line_number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    double values[kColumns];
    const char* cursor = line.c_str();
    for (int i = 0; i < kColumns; ++i) {
      char* end = nullptr;
      values[i] = std::strtod(cursor, &end);
      const char expected = i + 1 < kColumns ? ',' : '\0';
      if (end == cursor || *end != expected || !std::isfinite(values[i])) {
        throw InputError(source, "line " + std::to_string(line_number) + ": column " + std::to_string(i + 1) +
                                     " is not a finite number or the row has the wrong number of columns");
      }
      cursor = end + (expected ? 1 : 0);
    }
    samples.push_back(from_row(values));
  }
  if (samples.empty()) throw InputError(source, "no rows");
  return samples;
}

std::vector<TrajectorySample> read_trajectory_csv(const std::string& path) {
  return parse_trajectory_csv(io::read_text_file(path), path);
}

}  // namespace flatnav
