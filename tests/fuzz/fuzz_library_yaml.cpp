// libFuzzer target: the primitive library YAML reader. Any input either parses into a valid value or throws InputError.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

#include "flatnav/io/input_error.hpp"
#include "flatnav/io/primitive_library_yaml.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const flatnav::LibraryFile f = flatnav::parse_library_yaml(text, "fuzz");
    for (const auto& p : f.library.primitives)
      if (!(p.cost > 0.0)) __builtin_trap();
  } catch (const flatnav::InputError&) {
  }
  return 0;
}
