# OMPL 1.5 (Debian libompl-dev) exports variables, not targets: wrap them in flatnav::ompl.
if(NOT TARGET flatnav::ompl)
  find_package(ompl 1.5 REQUIRED)
  add_library(flatnav::ompl INTERFACE IMPORTED)
  set_target_properties(flatnav::ompl PROPERTIES
    INTERFACE_INCLUDE_DIRECTORIES "${OMPL_INCLUDE_DIRS}"
    INTERFACE_LINK_LIBRARIES "${OMPL_LIBRARIES}")
endif()
