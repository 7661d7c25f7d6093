#include "flatnav/io/trajectory_csv.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <sstream>
#include <system_error>
#include <thread>
#include <vector>

#include "flatnav/io/output_files.hpp"
#include "number_text.hpp"
#include "yaml_helpers.hpp"

namespace flatnav {
namespace {

constexpr int kColumns = 15;

constexpr std::size_t kRowRoom = kColumns * 32;  // write_general's room per value, and more

/// One sample's row, newline included, at `at` (with kRowRoom characters of room); returns its end.
char* format_row(char* at, const TrajectorySample& s) {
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
  at = std::to_chars(at, at + 32, values[0], std::chars_format::general, 17).ptr;
  for (int i = 1; i < kColumns; ++i) {
    *at++ = ',';
    at = io::write_general(at, values[i], 12);
  }
  *at++ = '\n';
  return at;
}

void write_row(std::FILE* out, const TrajectorySample& s) {
  char line[kRowRoom];
  std::fwrite(line, 1, static_cast<std::size_t>(format_row(line, s) - line), out);
}

/// Rows [first, last) of a chain's samples as text, and the samples themselves.
struct RowBlock {
  std::unique_ptr<char[]> text;  // room for kRowsPerBlock rows; only the pages written are touched
  std::size_t size = 0;
  std::vector<TrajectorySample> samples;

  void fill(const FlatConstants& k, const Chain& chain, double dt_s, long first, long last) {
    samples.clear();
    char* at = text.get();
    visit_samples(k, chain, dt_s, first, last, [&](const TrajectorySample& s) {
      at = format_row(at, s);
      samples.push_back(s);
    });
    size = static_cast<std::size_t>(at - text.get());
  }
};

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

void write_trajectory_csv(std::FILE* out, const std::vector<TrajectorySample>& samples) {
  std::fprintf(out, "%s\n", kTrajectoryCsvHeader);
  for (const TrajectorySample& s : samples) write_row(out, s);
}

void write_trajectory_csv(std::FILE* out, const FlatConstants& k, const Chain& chain, double dt_s, int threads,
                          const std::function<void(const TrajectorySample&)>& observe) {
  // Blocks of rows, one per thread at a time, written in order once all of them are made: the same
  // memory for each round, however long the plan.
  constexpr long kRowsPerBlock = kTrajectoryCsvRowsPerBlock;
  constexpr int kMostThreads = 8;  // the formatting scales no further than the writing
  std::fprintf(out, "%s\n", kTrajectoryCsvHeader);
  const long count = sample_count(chain, dt_s);
  const int workers =
      static_cast<int>(std::clamp<long>(threads, 1, std::clamp(count / kRowsPerBlock, 1L, long(kMostThreads))));
  std::vector<RowBlock> blocks(static_cast<std::size_t>(workers));
  for (RowBlock& block : blocks) {
    block.text.reset(new char[kRowsPerBlock * kRowRoom]);
    block.samples.reserve(kRowsPerBlock);
  }
  std::vector<std::exception_ptr> failures(blocks.size());
  for (long first = 0; first < count && !std::ferror(out); first += workers * kRowsPerBlock) {
    const auto rows_of = [&](int b) { return first + b * kRowsPerBlock; };
    const auto fill = [&](int b) {
      try {
        blocks[std::size_t(b)].fill(k, chain, dt_s, rows_of(b), rows_of(b + 1));
      } catch (...) {
        failures[std::size_t(b)] = std::current_exception();
      }
    };
    const int used = static_cast<int>(std::min<long>(workers, (count - first + kRowsPerBlock - 1) / kRowsPerBlock));
    {
      // Joined on the way out (std::jthread), whatever happens; a block whose thread cannot be started
      // is made here.
      std::vector<std::jthread> helpers;
      helpers.reserve(static_cast<std::size_t>(used));
      int b = 1;
      for (; b < used; ++b) {
        try {
          helpers.emplace_back([&fill, b] { fill(b); });
        } catch (const std::system_error&) {
          break;
        }
      }
      for (; b < used; ++b) fill(b);
      fill(0);
    }
    for (const std::exception_ptr& failure : failures)
      if (failure) std::rethrow_exception(failure);
    for (int b = 0; b < used; ++b) {
      const RowBlock& block = blocks[std::size_t(b)];
      if (observe)
        for (const TrajectorySample& s : block.samples) observe(s);
      std::fwrite(block.text.get(), 1, block.size, out);
    }
  }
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
