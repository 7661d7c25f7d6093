#include "number_text.hpp"

#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>

namespace flatnav::io {
namespace {

/// 10^k for 0 <= k <= 22: every one exact in a double.
constexpr double kExactPowers[23] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,  1e8,  1e9,  1e10, 1e11,
                                     1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};

constexpr char kPairs[] =
    "00010203040506070809101112131415161718192021222324252627282930313233343536373839"
    "40414243444546474849505152535455565758596061626364656667686970717273747576777879"
    "8081828384858687888990919293949596979899";

char* write_digits(char* at, std::uint64_t m, int count) {  // exactly `count` digits, leading zeros kept
  int i = count;
  for (; i >= 2; i -= 2, m /= 100) {
    const char* pair = kPairs + 2 * (m % 100);
    at[i - 2] = pair[0], at[i - 1] = pair[1];
  }
  if (i == 1) at[0] = static_cast<char>('0' + m % 10);
  return at + count;
}

/// The nearest whole number to x in [0, 2^52), ties to even, without a library call.
double round_to_whole(double x) {
  constexpr double kShift = 4503599627370496.0;  // 2^52: adding it leaves no fraction bits
  return (x + kShift) - kShift;
}

/// floor(log2 a) for a positive normal double, from its exponent bits.
int binary_exponent(double a) {
  std::uint64_t bits = 0;
  std::memcpy(&bits, &a, sizeof bits);
  return static_cast<int>((bits >> 52) & 0x7ff) - 1023;
}

/// Strips the trailing zeros of m (`digits` long, one digit kept at least): how many digits remain.
int strip_trailing_zeros(std::uint64_t& m, int digits) {
  while (digits > 1 && m % 10 == 0) m /= 10, --digits;
  return digits;
}

char* write_exact(char* at, double value, int digits) {
  return std::to_chars(at, at + 32, value, std::chars_format::general, digits).ptr;
}

}  // namespace

char* write_general(char* at, double value, int digits) {
  const double a = std::fabs(value);
  if (!(a >= 1e-300 && a <= 1e300)) return write_exact(at, value, digits);  // zero, subnormal, huge, NaN
  // The decimal exponent e, 10^e <= a < 10^(e+1), from the binary one (floor(b log10 2), with
  // 1233 / 4096 for log10 2, is e or e - 1); the rounded digits settle it.
  int e = (binary_exponent(a) * 1233) >> 12;
  const auto scaled = [&](int exponent, double& m) {
    const int k = digits - 1 - exponent;
    if (k < -22 || k > 22) return false;
    const double x = k >= 0 ? a * kExactPowers[k] : a / kExactPowers[-k];  // below 10^16
    m = round_to_whole(x);
    return true;
  };
  double m = 0.0;
  if (!scaled(e, m)) return write_exact(at, value, digits);
  const double top = kExactPowers[digits];
  if (m >= top) {  // the exponent was one low (or the digits rounded up to the next power)
    if (!scaled(++e, m)) return write_exact(at, value, digits);
    if (m >= top) m = top / 10.0, ++e;  // 9.99..95 rounded up to 10.0..0
  } else if (m < top / 10.0) {
    if (!scaled(--e, m)) return write_exact(at, value, digits);
  }
  auto kept_digits = static_cast<std::uint64_t>(m);
  const int kept = strip_trailing_zeros(kept_digits, digits);
  if (value < 0.0) *at++ = '-';
  char text[16];
  write_digits(text, kept_digits, kept);
  if (e < -4 || e >= digits) {  // d.ddde+XX, as %g
    *at++ = text[0];
    if (kept > 1) {
      *at++ = '.';
      for (int i = 1; i < kept; ++i) *at++ = text[i];
    }
    *at++ = 'e';
    *at++ = e < 0 ? '-' : '+';
    const int magnitude = std::abs(e);
    return magnitude >= 100 ? write_digits(at, std::uint64_t(magnitude), 3)
                            : write_digits(at, std::uint64_t(magnitude), 2);
  }
  if (e < 0) {  // 0.000ddd
    *at++ = '0';
    *at++ = '.';
    for (int i = -1; i > e; --i) *at++ = '0';
    for (int i = 0; i < kept; ++i) *at++ = text[i];
    return at;
  }
  for (int i = 0; i <= e; ++i) *at++ = i < kept ? text[i] : '0';  // the whole part
  if (kept > e + 1) {
    *at++ = '.';
    for (int i = e + 1; i < kept; ++i) *at++ = text[i];
  }
  return at;
}

}  // namespace flatnav::io
