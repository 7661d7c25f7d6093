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

/// m < 10^16 as sixteen digits, leading zeros kept: two halves of eight, each in pairs (32-bit
/// divisions by constants, which compile to multiplications).
void write_sixteen_digits(char* text, std::uint64_t m) {
  const auto eight = [](char* at, std::uint32_t v) {
    const std::uint32_t high = v / 10000, low = v % 10000;
    std::memcpy(at, kPairs + 2 * (high / 100), 2);
    std::memcpy(at + 2, kPairs + 2 * (high % 100), 2);
    std::memcpy(at + 4, kPairs + 2 * (low / 100), 2);
    std::memcpy(at + 6, kPairs + 2 * (low % 100), 2);
  };
  eight(text, static_cast<std::uint32_t>(m / 100000000));
  eight(text + 8, static_cast<std::uint32_t>(m % 100000000));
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
  // The digits in text[0, digits), and zeros after them: the copies below move a fixed 15 bytes
  // (one instruction, no loop) and keep the characters they need.
  char sixteen[32];
  write_sixteen_digits(sixteen, static_cast<std::uint64_t>(m));
  std::memset(sixteen + 16, '0', 16);
  const char* text = sixteen + 16 - digits;
  int kept = digits;  // without the trailing zeros, one digit at least
  while (kept > 1 && text[kept - 1] == '0') --kept;
  *at = '-';
  at += value < 0.0 ? 1 : 0;
  if (e < -4 || e >= digits) {  // d.ddde+XX, as %g
    *at++ = text[0];
    if (kept > 1) {
      *at++ = '.';
      std::memcpy(at, text + 1, 15);
      at += kept - 1;
    }
    *at++ = 'e';
    *at++ = e < 0 ? '-' : '+';
    const int magnitude = std::abs(e);
    if (magnitude >= 100) *at++ = static_cast<char>('0' + magnitude / 100);
    std::memcpy(at, kPairs + 2 * (magnitude % 100), 2);
    return at + 2;
  }
  if (e < 0) {  // 0.000ddd
    std::memcpy(at, "0.0000", 6);
    at += 1 - e;
    std::memcpy(at, text, 15);
    return at + kept;
  }
  std::memcpy(at, text, 15);  // the whole part: e + 1 digits, the zeros among them included
  at += e + 1;
  if (kept <= e + 1) return at;
  *at = '.';
  std::memcpy(at + 1, text + e + 1, 15);
  return at + 1 + (kept - (e + 1));
}

}  // namespace flatnav::io
