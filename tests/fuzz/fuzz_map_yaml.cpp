// libFuzzer target: the map_server YAML reader. Any input either parses or throws InputError.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

#include "flatnav/io/input_error.hpp"
#include "flatnav/io/map_readers.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    const flatnav::MapServerSpec spec =
        flatnav::parse_map_server_yaml(std::string(reinterpret_cast<const char*>(data), size), "fuzz");
    if (!(spec.resolution_m > 0.0) || !std::isfinite(spec.origin_x_m) || spec.free_thresh > spec.occupied_thresh) {
      __builtin_trap();  // the reader promised a valid spec
    }
  } catch (const flatnav::InputError&) {
  }
  return 0;
}
