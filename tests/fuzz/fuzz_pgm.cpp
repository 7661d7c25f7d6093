// libFuzzer target: the PGM reader. Any input either parses or throws InputError.
#include <cstddef>
#include <cstdint>
#include <string>

#include "flatnav/io/input_error.hpp"
#include "flatnav/io/map_readers.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    const flatnav::PgmImage image = flatnav::parse_pgm(std::string(reinterpret_cast<const char*>(data), size), "fuzz");
    if (image.pixels.size() != std::size_t(image.width) * image.height) __builtin_trap();
  } catch (const flatnav::InputError&) {
  }
  return 0;
}
