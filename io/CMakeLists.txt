# flatnav_io: the I/O edge of the library. Every file format flatnav reads or writes lives here: robot
# and primitive-library YAML, trajectory requests, ROS map_server YAML + PGM (read and written),
# Moving AI and OctoMap maps, trajectory and simulation-log CSV, ROS 1 bags (written without ROS),
# JSON report lines, the pictures (SVG charts, map views, PNG rasters), loading a robot and a
# primitive library by path with their defaults, and the atomic, checked writing of every output. Readers
# throw flatnav::InputError (the only exceptions in the library) and never return a half-read value;
# yaml-cpp and OctoMap are private, so the math libraries below (primitives, maps, sim) stay free of
# file formats and a consumer of io sees neither.
find_package(PNG REQUIRED)
flatnav_library(io
  SOURCES
    src/yaml_helpers.cpp
    src/number_text.cpp
    src/output_files.cpp
    src/input_checks.cpp
    src/robot_yaml.cpp
    src/primitive_library_yaml.cpp
    src/trajectory_request.cpp
    src/trajectory_csv.cpp
    src/map_server.cpp
    src/moving_ai.cpp
    src/octomap_reader.cpp
    src/map_loader.cpp
    src/map_cache.cpp
    src/map_writer.cpp
    src/log_csv.cpp
    src/rosbag.cpp
    src/json_line.cpp
    src/svg_plot.cpp
    src/raster.cpp
    src/map_view.cpp
    src/trip_bag.cpp
    src/trip_svg.cpp
    src/pictures.cpp
  PUBLIC flatnav::primitives flatnav::maps flatnav::sim
  PRIVATE yaml-cpp octomap octomath PNG::PNG)
