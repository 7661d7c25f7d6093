#pragma once
// Running the real `flatnav` executable from tests: exit code, stdout, stderr.
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace flatnav::cli_test {

namespace fs = std::filesystem;

struct CliRun {
  int exit_code;
  std::string out;
  std::string err;
};

inline std::filesystem::path work_dir() {
  static const std::filesystem::path dir = [] {
    std::filesystem::path d = std::filesystem::temp_directory_path() / ("flatnav_cli_" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    return d;
  }();
  return dir;
}

inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

inline CliRun flatnav(const std::string& args) {
  const std::filesystem::path out = work_dir() / "stdout.txt", err = work_dir() / "stderr.txt";
  const std::string command = std::string("timeout 10 ") + FLATNAV_EXE + " " + args + " >" + out.string() + " 2>" +
                              err.string() + " </dev/null";
  const int status = std::system(command.c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, slurp(out), slurp(err)};
}

inline std::filesystem::path write(const std::string& name, const std::string& text) {
  const std::filesystem::path p = work_dir() / name;
  std::ofstream(p) << text;
  return p;
}

/// The number after "key": in a one-line JSON object, NaN when absent.
inline double json_number(const std::string& json, const std::string& key) {
  const auto at = json.find("\"" + key + "\": ");
  return at == std::string::npos ? NAN : std::stod(json.substr(at + key.size() + 4));
}

}  // namespace flatnav::cli_test
