# flatnav: flat-output trajectory generation and navigation for the ballbot.
# One library target per top-level folder; folders depend one way:
# primitives <- control <- sim; primitives <- maps <- planner; (planner, control) <- nav;
# (nav, sim) <- trips; io (every file format) on primitives, maps and sim; (trips, io) <- campaigns;
# apps (the CLI), python and ros on all of them (docs/architecture.md).
cmake_minimum_required(VERSION 3.25)
project(flatnav VERSION 0.1.0 LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(FLATNAV_BUILD_CLI "Build the flatnav command (off only where the ROS package builds the libraries alone)" ON)
option(FLATNAV_BUILD_TESTS "Build the GoogleTest suite" ON)
option(FLATNAV_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(FLATNAV_FUZZ "Build the libFuzzer targets (clang; instruments everything with ASan + UBSan)" OFF)
option(FLATNAV_HEADER_CHECK "Compile every public header on its own (a build-time check; the sanitizer build skips it)" ON)
# The ROS 1 nodes (ros/): on by default where Debian's roscpp is installed (scripts/install-ros-deps.sh).
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(FLATNAV_ROS QUIET IMPORTED_TARGET roscpp nav_msgs geometry_msgs std_msgs rosgraph_msgs tf2_ros
                    actionlib move_base_msgs diagnostic_msgs sensor_msgs trajectory_msgs)
endif()
option(FLATNAV_BUILD_ROS "Build the ROS 1 nodes in ros/ (needs scripts/install-ros-deps.sh)" ${FLATNAV_ROS_FOUND})

# The Python module (python/): pybind11 and NumPy for /usr/bin/python3 (scripts/install-deps.sh).
option(FLATNAV_BUILD_PYTHON "Build the flatnav Python module in python/" ON)

option(FLATNAV_WERROR "Treat warnings as errors (CI builds with it on)" OFF)
add_compile_options(-Wall -Wextra -Wpedantic)
# No code reads errno after a math call: without it, sqrt is one instruction, with no branch to the
# library for a negative argument (the collision checks' inner loop takes a square root per step).
add_compile_options(-fno-math-errno)
if(FLATNAV_WERROR)
  add_compile_options(-Werror)
endif()
if(FLATNAV_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all -g)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Threads REQUIRED)
find_package(yaml-cpp 0.7 REQUIRED)
find_package(CLI11 2 REQUIRED)
find_package(octomap 1.9 REQUIRED)
# NLopt (libnlopt-dev): Debian ships two CMake configs of that name, so find the C library directly.
find_library(NLOPT_LIBRARY nlopt REQUIRED)
find_path(NLOPT_INCLUDE_DIR nlopt.h REQUIRED)
include(cmake/flatnavOmpl.cmake)
if(FLATNAV_BUILD_PYTHON)
  # The module is a shared object: every library linked into it is position-independent code.
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
  if(NOT Python_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python_EXECUTABLE /usr/bin/python3)  # Debian's, where its python3-* modules are
  endif()
  find_package(Python 3 REQUIRED COMPONENTS Interpreter Development.Module)
  find_package(pybind11 2.10 CONFIG REQUIRED)
endif()
include(cmake/flatnavLibrary.cmake)

add_subdirectory(primitives)
add_subdirectory(control)
add_subdirectory(maps)
add_subdirectory(sim)
add_subdirectory(io)
add_subdirectory(planner)
add_subdirectory(nav)
add_subdirectory(trips)
add_subdirectory(campaigns)
if(FLATNAV_BUILD_CLI)
  add_subdirectory(apps)
endif()
if(FLATNAV_BUILD_PYTHON)
  add_subdirectory(python)
endif()
if(FLATNAV_BUILD_ROS)
  if(NOT FLATNAV_ROS_FOUND)
    message(FATAL_ERROR "FLATNAV_BUILD_ROS is on but roscpp and its messages were not found: run scripts/install-ros-deps.sh")
  endif()
  enable_testing()  # the ros label's end-to-end test, also without FLATNAV_BUILD_TESTS
  add_subdirectory(ros)
endif()

if(FLATNAV_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(FLATNAV_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
if(FLATNAV_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()

# ---- Install and export: find_package(flatnav) + target_link_libraries(app flatnav::flatnav) ----
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
add_library(flatnav_all INTERFACE)
set_target_properties(flatnav_all PROPERTIES EXPORT_NAME flatnav)
target_link_libraries(flatnav_all INTERFACE flatnav_primitives flatnav_control flatnav_maps flatnav_sim flatnav_io flatnav_planner flatnav_nav flatnav_trips)
foreach(lib primitives control maps sim io planner nav trips)
  set_target_properties(flatnav_${lib} PROPERTIES EXPORT_NAME ${lib})
  install(DIRECTORY ${lib}/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endforeach()
install(TARGETS flatnav_primitives flatnav_control flatnav_maps flatnav_sim flatnav_io flatnav_planner flatnav_nav flatnav_trips flatnav_all
        EXPORT flatnavTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
if(FLATNAV_BUILD_CLI)
  install(TARGETS flatnav RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
install(EXPORT flatnavTargets NAMESPACE flatnav:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/flatnav)
configure_package_config_file(cmake/flatnavConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/flatnavConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/flatnav)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/flatnavConfigVersion.cmake COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/flatnavConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/flatnavConfigVersion.cmake
              cmake/flatnavOmpl.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/flatnav)
install(DIRECTORY config/ DESTINATION ${CMAKE_INSTALL_DATADIR}/flatnav)

# Every public header compiles on its own.
if(FLATNAV_HEADER_CHECK)
  file(GLOB_RECURSE FLATNAV_PUBLIC_HEADERS CONFIGURE_DEPENDS
       ${PROJECT_SOURCE_DIR}/primitives/include/*.hpp ${PROJECT_SOURCE_DIR}/maps/include/*.hpp
       ${PROJECT_SOURCE_DIR}/control/include/*.hpp ${PROJECT_SOURCE_DIR}/sim/include/*.hpp ${PROJECT_SOURCE_DIR}/io/include/*.hpp ${PROJECT_SOURCE_DIR}/planner/include/*.hpp
       ${PROJECT_SOURCE_DIR}/nav/include/*.hpp ${PROJECT_SOURCE_DIR}/trips/include/*.hpp)
  set(FLATNAV_HEADER_CHECKS)
  foreach(header ${FLATNAV_PUBLIC_HEADERS})
    file(RELATIVE_PATH rel ${PROJECT_SOURCE_DIR} ${header})
    string(MAKE_C_IDENTIFIER ${rel} id)
    set(tu ${CMAKE_CURRENT_BINARY_DIR}/header_check/${id}.cpp)
    file(WRITE ${tu}.in "#include \"${header}\"\n")
    configure_file(${tu}.in ${tu} COPYONLY)
    list(APPEND FLATNAV_HEADER_CHECKS ${tu})
  endforeach()
  add_library(flatnav_header_check OBJECT ${FLATNAV_HEADER_CHECKS})
  target_link_libraries(flatnav_header_check PRIVATE flatnav_all)
endif()
