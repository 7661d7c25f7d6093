#pragma once
// How the minimum-crackle QP's constant tables are computed: the nonic's Hermite interpolation on
// unit time, its crackle in end-jet form, and the solve operator of every pattern of fixed end-jet
// components. All in long double, so the stored doubles are correct to the last digit. Not part of
// the library: the build runs it once (tools/generate_qp_tables.cpp writes the tables as a source
// file), and a test checks the compiled tables against it bit for bit.

#include <array>

namespace flatnav::qp_tables {

inline constexpr int kSize = 10;                   ///< Nonic coefficients, and end-jet components (5 per end).
inline constexpr int kPatterns = 1 << kSize;       ///< Patterns of fixed end-jet components (bit i: component i fixed).
using Matrix = std::array<double, kSize * kSize>;  ///< Column-major, as Eigen stores a 10 x 10.

struct Tables {
  /// c = hermite_inverse * (S^(j)(0), j = 0..4, S^(j)(1), j = 0..4) on unit time.
  alignas(64) Matrix hermite_inverse{};
  /// The crackle of the unit-time nonic as a form in its end jets: w' hermite_cost w.
  alignas(64) Matrix hermite_cost{};
  /// Per pattern: c = operator * w (free components of w ignored) minimizes the crackle with the
  /// fixed components held; valid false where the free part is not pinned down by the cost.
  alignas(64) std::array<Matrix, kPatterns> pattern_operators{};  // each 800 bytes: every one 16-byte aligned
  std::array<bool, kPatterns> pattern_valid{};
};

/// Computes every table (about 5 ms; the build does it, never a solve).
[[nodiscard]] Tables build_tables();

}  // namespace flatnav::qp_tables
