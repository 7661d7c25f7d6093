// libFuzzer target: the trajectory CSV reader. Any input either parses into a valid value or throws InputError.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

#include "flatnav/io/input_error.hpp"
#include "flatnav/io/trajectory_csv.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const auto samples = flatnav::parse_trajectory_csv(text, "fuzz");
    for (const auto& s : samples)
      if (!std::isfinite(s.t_s)) __builtin_trap();
  } catch (const flatnav::InputError&) {
  }
  return 0;
}
