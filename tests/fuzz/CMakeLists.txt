# libFuzzer targets (clang, -DFLATNAV_FUZZ=ON; scripts/fuzz.sh builds and runs them): one per reader
# of outside input. Each input must parse into a valid value or throw InputError; anything else
# (a crash, a sanitizer report, another exception, a broken promise) is a finding.
foreach(target fuzz_pgm fuzz_map_yaml fuzz_moving_ai fuzz_octomap fuzz_trajectory_request fuzz_robot_yaml
               fuzz_library_yaml fuzz_trajectory_csv)
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE flatnav::io)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()
