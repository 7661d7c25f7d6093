// libFuzzer target: the trajectory request YAML reader. Any input either parses into a valid value or throws
// InputError.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

#include "flatnav/io/input_error.hpp"
#include "flatnav/io/trajectory_request.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const flatnav::TrajectoryRequest r = flatnav::parse_trajectory_request(text, "fuzz");
    if (r.keyframes.size() < 2) __builtin_trap();  // a valid request has a start and an end
  } catch (const flatnav::InputError&) {
  }
  return 0;
}
