# python: the `flatnav` Python module (pybind11). The compiled part, flatnav._flatnav, binds the
# libraries' value types and calls (robot, segments and chains, maps, the planner, the simulation,
# trips) with NumPy arrays; flatnav/__init__.py adds the plain Python around it (plan reports as
# dataclasses). The package is assembled in the build tree (build/python/flatnav, importable with
# PYTHONPATH=build/python) and installed under the prefix's site-packages. Builds on io, planner,
# nav, trips and campaigns, like apps.
pybind11_add_module(flatnav_python MODULE
  src/module.cpp
  src/bind_primitives.cpp
  src/bind_maps.cpp
  src/bind_planning.cpp
  src/bind_campaigns.cpp)
target_link_libraries(flatnav_python PRIVATE flatnav::io flatnav::planner flatnav::trips flatnav::campaigns)
set(FLATNAV_PYTHON_PACKAGE ${CMAKE_BINARY_DIR}/python/flatnav)
set_target_properties(flatnav_python PROPERTIES
  OUTPUT_NAME _flatnav
  LIBRARY_OUTPUT_DIRECTORY ${FLATNAV_PYTHON_PACKAGE})
# The pure-Python files beside the module, copied whenever they change, so that the build tree is a package.
set(FLATNAV_PYTHON_FILES __init__.py __init__.pyi _flatnav.pyi py.typed distributed.py)
set(FLATNAV_PYTHON_COPIES)
foreach(file IN LISTS FLATNAV_PYTHON_FILES)
  add_custom_command(OUTPUT ${FLATNAV_PYTHON_PACKAGE}/${file}
    COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/flatnav/${file} ${FLATNAV_PYTHON_PACKAGE}/${file}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/flatnav/${file})
  list(APPEND FLATNAV_PYTHON_COPIES ${FLATNAV_PYTHON_PACKAGE}/${file})
endforeach()
add_custom_target(flatnav_python_files ALL DEPENDS ${FLATNAV_PYTHON_COPIES})
add_dependencies(flatnav_python flatnav_python_files)

# Installed as <prefix>/lib/python3/dist-packages/flatnav (Debian's layout; FLATNAV_PYTHON_INSTALL_DIR
# moves it).
set(FLATNAV_PYTHON_INSTALL_DIR lib/python3/dist-packages CACHE STRING "Where the flatnav package is installed, under the prefix")
install(TARGETS flatnav_python LIBRARY DESTINATION ${FLATNAV_PYTHON_INSTALL_DIR}/flatnav)
foreach(file IN LISTS FLATNAV_PYTHON_FILES)
  install(FILES flatnav/${file} DESTINATION ${FLATNAV_PYTHON_INSTALL_DIR}/flatnav)
endforeach()
