// libFuzzer target: the Moving AI .map reader. Any input either parses into a valid value or throws InputError.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

#include "flatnav/io/input_error.hpp"
#include "flatnav/io/map_readers.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const flatnav::OccupancyGrid g = flatnav::parse_moving_ai(text, "fuzz", 0.5);
    if (g.cells.size() != std::size_t(g.width) * g.height) __builtin_trap();
  } catch (const flatnav::InputError&) {
  }
  return 0;
}
