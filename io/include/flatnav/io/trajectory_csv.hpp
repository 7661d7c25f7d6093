#pragma once
// Trajectory CSV files, one row per sample:
//   t,x,y,vx,vy,lean_x,lean_y,lean_rate_x,lean_rate_y,lean_accel_x,lean_accel_y,theta_x,theta_y,tau_x,tau_y
// SI units and radians; t with 17 significant digits, the rest with 12.

#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include "flatnav/primitives/trajectory_sampling.hpp"

namespace flatnav {

inline constexpr const char* kTrajectoryCsvHeader =
    "t,x,y,vx,vy,lean_x,lean_y,lean_rate_x,lean_rate_y,lean_accel_x,lean_accel_y,theta_x,theta_y,tau_x,tau_y";

/// Streams the CSV of the samples, header first.
void write_trajectory_csv(std::FILE* out, const std::vector<TrajectorySample>& samples);

/// The rows write_trajectory_csv(FILE*, k, chain, ...) makes at a time on one thread: about 1 MB of
/// text and samples, reused block after block (fewer fresh pages than larger blocks, and in cache).
inline constexpr long kTrajectoryCsvRowsPerBlock = 2048;

/// Streams the CSV of `chain` sampled every dt_s (the rows of sample_trajectory(k, chain, dt_s)),
/// header first, without keeping them: blocks of rows are made on up to `threads` threads and written
/// in order. `observe`, when set, sees every sample once, in order, on the calling thread.
void write_trajectory_csv(std::FILE* out, const FlatConstants& k, const Chain& chain, double dt_s, int threads,
                          const std::function<void(const TrajectorySample&)>& observe = {});

/// Writes the CSV atomically (io::write_atomically): a failure leaves no partial file. Throws
/// InputError when the file cannot be written.
void write_trajectory_csv(const std::string& path, const std::vector<TrajectorySample>& samples);

/// Parses a trajectory CSV. Throws InputError on a wrong header, a short row or a non-number.
[[nodiscard]] std::vector<TrajectorySample> read_trajectory_csv(const std::string& path);
[[nodiscard]] std::vector<TrajectorySample> parse_trajectory_csv(const std::string& text, const std::string& source);

}  // namespace flatnav
