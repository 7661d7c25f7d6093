# flatnav_library(<name> SOURCES ... [PUBLIC deps ...] [PRIVATE deps ...])
# One library per top-level folder: flatnav_<name>, alias flatnav::<name>, its include/ folder public
# (from the build tree, and as include/ once installed). Its detail/ folder, when it has one, holds
# headers the other libraries and the tests of this tree share but that are not the API: on the
# include path in the build tree only, and never installed.
function(flatnav_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC;PRIVATE" ${ARGN})
  add_library(flatnav_${name} ${ARG_SOURCES})
  add_library(flatnav::${name} ALIAS flatnav_${name})
  target_include_directories(flatnav_${name} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:include>)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/detail)
    target_include_directories(flatnav_${name} PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/detail>)
  endif()
  target_compile_features(flatnav_${name} PUBLIC cxx_std_20)  # consumers compile the headers as C++20 too
  target_link_libraries(flatnav_${name} PUBLIC ${ARG_PUBLIC} PRIVATE ${ARG_PRIVATE})
endfunction()
