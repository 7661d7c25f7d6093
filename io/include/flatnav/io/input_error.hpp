#pragma once
// The one exception type of flatnav's I/O edge: bad input from a file or the
// command line. Its message is one line that names the file and the problem.
// The CLI turns it into exit code 2; math code never throws.

#include <stdexcept>
#include <string>

namespace flatnav {

class InputError : public std::runtime_error {
 public:
  InputError(const std::string& source, const std::string& problem) : std::runtime_error(source + ": " + problem) {}
};

}  // namespace flatnav
