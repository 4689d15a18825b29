# python: the `fruitcover` Python package (pybind11 module fruitcover._core + the pure-Python
# parts), assembled in ${PROJECT_BINARY_DIR}/python/fruitcover: `PYTHONPATH=build/python python3`.
set(FRUITCOVER_PYTHON AUTO CACHE STRING "Build the Python package: AUTO, ON or OFF")
set_property(CACHE FRUITCOVER_PYTHON PROPERTY STRINGS AUTO ON OFF)
if(FRUITCOVER_PYTHON STREQUAL "OFF")
  return()
endif()
# Debian's python3 (the one with python3-numpy and whose ABI Debian's pybind11 targets); another
# python3 first on PATH (pyenv, a venv) would be picked otherwise.
if(EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "python3 for the Python package (Debian's)")
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(Python COMPONENTS Interpreter Development.Module QUIET)
find_package(pybind11 CONFIG QUIET)
if(NOT (Python_FOUND AND pybind11_FOUND))
  if(FRUITCOVER_PYTHON STREQUAL "ON")
    message(FATAL_ERROR "FRUITCOVER_PYTHON=ON but pybind11 or the Python headers are missing: run scripts/setup.sh "
                        "(pybind11-dev python3-dev python3-numpy), or configure with -DFRUITCOVER_PYTHON=OFF")
  endif()
  message(STATUS "fruitcover: pybind11 or python3-dev missing, the Python package is not built")
  return()
endif()
message(STATUS "fruitcover: building the Python package for ${Python_EXECUTABLE} (pybind11 ${pybind11_VERSION})")

set(package_dir ${PROJECT_BINARY_DIR}/python/fruitcover)
# NO_EXTRAS: no link-time optimisation (the work is in the static libraries, built without it; LTO
# only lengthened the link).
pybind11_add_module(fruitcover_python MODULE NO_EXTRAS src/module.cpp)
set_target_properties(fruitcover_python PROPERTIES OUTPUT_NAME _core LIBRARY_OUTPUT_DIRECTORY ${package_dir} UNITY_BUILD OFF)
target_link_libraries(fruitcover_python PRIVATE fruitcover::sim fruitcover::eval fruitcover::planning fruitcover::robot
                                                fruitcover::map fruitcover::perception fruitcover::renderer fruitcover::sensor
                                                fruitcover::scene fruitcover::core nlohmann_json::nlohmann_json fruitcover_options)
# pybind11 headers trip -Wshadow and -Wold-style-cast; they are a system library here.
target_include_directories(fruitcover_python SYSTEM PRIVATE ${pybind11_INCLUDE_DIRS})

# The pure-Python parts beside the module, refreshed on every build.
file(GLOB python_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fruitcover/*.py)
add_custom_target(fruitcover_python_sources ALL
  COMMAND ${CMAKE_COMMAND} -E make_directory ${package_dir}
  COMMAND ${CMAKE_COMMAND} -E copy_if_different ${python_sources} ${package_dir}
  COMMENT "Python package sources → ${package_dir}")
add_dependencies(fruitcover_python fruitcover_python_sources)

# pytest over the package, and the examples, each as it stands.
add_test(NAME python_tests
         COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests)
set_tests_properties(python_tests PROPERTIES TIMEOUT 900 LABELS "python"
                     ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;FRUITCOVER_EXE=$<TARGET_FILE:fruitcover>;MPLBACKEND=Agg")
file(GLOB python_examples CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/examples/python/*.py)
foreach(example ${python_examples})
  get_filename_component(name ${example} NAME_WE)
  add_test(NAME python_example_${name} COMMAND ${Python_EXECUTABLE} ${example} --quick --out ${PROJECT_BINARY_DIR}/examples/${name})
  set_tests_properties(python_example_${name} PROPERTIES TIMEOUT 600 LABELS "python"
                       ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;MPLBACKEND=Agg")
endforeach()
