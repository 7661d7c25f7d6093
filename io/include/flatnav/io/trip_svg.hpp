#pragma once
// The picture of one trip (`flatnav run`'s run.svg): the executed path over the map, coloured by
// speed, with the first plan, the pushes and the re-plans marked; below it the executed and planned
// lean and the speed over time against their limits.

#include <string>

#include "flatnav/io/trip_record.hpp"

namespace flatnav::io {

/// The SVG document; `title` heads it, followed by the trip's verdict.
[[nodiscard]] std::string trip_svg(const std::string& title, const TripRecord& trip);

}  // namespace flatnav::io
