# Shared compile settings and helpers for the per-stage library targets.

add_library(fruitcover_options INTERFACE)
target_compile_options(fruitcover_options INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor
                                                    -Wold-style-cast -Wcast-align -Woverloaded-virtual
                                                    # GCC 12 false positive on std::string concatenation at -O3
                                                    # (GCC bug 105329); the warning is reliable on newer compilers.
                                                    $<$<CXX_COMPILER_ID:GNU>:-Wno-restrict>
                                                    # clang reports, at our call sites, deprecations inside
                                                    # third-party headers (libstdc++ 12's stable_sort uses
                                                    # get_temporary_buffer, OctoMap's iterators std::iterator).
                                                    $<$<CXX_COMPILER_ID:Clang>:-Wno-deprecated-declarations>)
if(FRUITCOVER_WERROR)
  target_compile_options(fruitcover_options INTERFACE -Werror)
endif()
if(FRUITCOVER_SANITIZE)
  # GCC's -Wmaybe-uninitialized gives false positives inside libstdc++ under the sanitizers'
  # instrumentation (GCC documents this); the release build keeps the warning.
  target_compile_options(fruitcover_options INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer
                                                      -fno-sanitize-recover=undefined $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>)
  target_link_options(fruitcover_options INTERFACE -fsanitize=address,undefined)
endif()
if(FRUITCOVER_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "FRUITCOVER_FUZZ needs clang (libFuzzer): configure with CXX=clang++-19")
  endif()
  target_compile_options(fruitcover_options INTERFACE -fsanitize=fuzzer-no-link)
endif()

# fruitcover_check_headers(<target> <include_dir>): compiles every public header under
# <include_dir> alone (a translation unit that includes only it, twice, to test its guard) with
# nothing but the usage requirements of fruitcover_<target>. A header that uses something it does
# not include, or includes a layer its target does not link, fails to build.
function(fruitcover_check_headers target include_dir)
  if(NOT FRUITCOVER_CHECK_LAYERS)
    return()
  endif()
  file(GLOB_RECURSE headers RELATIVE ${include_dir} CONFIGURE_DEPENDS ${include_dir}/*.hpp)
  set(sources)
  foreach(header ${headers})
    string(MAKE_C_IDENTIFIER ${header} id)
    set(source ${CMAKE_CURRENT_BINARY_DIR}/header_check/${id}.cpp)
    file(GENERATE OUTPUT ${source} CONTENT "#include \"${header}\"\n#include \"${header}\"\n")
    list(APPEND sources ${source})
  endforeach()
  if(sources)
    add_library(fruitcover_${target}_header_check OBJECT ${sources})
    set_target_properties(fruitcover_${target}_header_check PROPERTIES UNITY_BUILD OFF)  # each header alone
    target_link_libraries(fruitcover_${target}_header_check PRIVATE fruitcover_${target} fruitcover_options)
  endif()
endfunction()

# fruitcover_add_library(<stage> SOURCES ... DEPS ...): library target fruitcover_<stage>
# with public headers under <stage>/include/fruitcover/<stage>/.
function(fruitcover_add_library stage)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(fruitcover_${stage} ${ARG_SOURCES})
  add_library(fruitcover::${stage} ALIAS fruitcover_${stage})
  target_include_directories(fruitcover_${stage} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(fruitcover_${stage} PUBLIC ${ARG_DEPS} PRIVATE fruitcover_options ${ARG_PRIVATE_DEPS})
  fruitcover_check_headers(${stage} ${CMAKE_CURRENT_SOURCE_DIR}/include)
endfunction()

# The libraries a target links, directly or through others (its link closure), as short names:
# fruitcover targets without the prefix ("map"), imported targets and library files by their
# own names ("embree", "octomap", "opencv_core", "assimp").
function(fruitcover_link_closure target out_var)
  set(pending ${target})
  set(seen)
  set(names)
  while(pending)
    list(POP_FRONT pending current)
    if(current IN_LIST seen)
      continue()
    endif()
    list(APPEND seen ${current})
    if(TARGET ${current})
      get_target_property(aliased ${current} ALIASED_TARGET)
      if(aliased)
        set(current ${aliased})
      endif()
      set(deps)
      get_target_property(type ${current} TYPE)
      get_target_property(interface ${current} INTERFACE_LINK_LIBRARIES)
      if(interface)
        list(APPEND deps ${interface})
      endif()
      if(NOT type STREQUAL "INTERFACE_LIBRARY")
        get_target_property(direct ${current} LINK_LIBRARIES)
        if(direct)
          list(APPEND deps ${direct})
        endif()
      endif()
      foreach(dep ${deps})
        string(REGEX REPLACE "^\\$<LINK_ONLY:(.*)>$" "\\1" dep "${dep}")
        if(dep MATCHES "^\\$<" OR dep MATCHES "^-")
          continue()
        endif()
        list(APPEND pending ${dep})
      endforeach()
    endif()
    set(name ${current})
    string(REGEX REPLACE "^fruitcover_" "" name "${name}")
    string(REGEX REPLACE "^.*::" "" name "${name}")
    get_filename_component(name "${name}" NAME)
    string(REGEX REPLACE "^lib" "" name "${name}")
    string(REGEX REPLACE "\\.(so|a)(\\..*)?$" "" name "${name}")
    list(APPEND names ${name})
  endwhile()
  string(REGEX REPLACE "^fruitcover_" "" self "${target}")
  list(REMOVE_ITEM names options testsupport ${self})
  list(REMOVE_DUPLICATES names)
  list(SORT names)
  set(${out_var} ${names} PARENT_SCOPE)
endfunction()

# Writes each layer's link closure to layers.txt for the `layering` test (cmake/CheckLayers.cmake),
# which compares it with the rules in cmake/LayerRules.cmake.
function(fruitcover_write_link_closures)
  set(text "")
  foreach(target ${ARGN})
    fruitcover_link_closure(fruitcover_${target} closure)
    string(APPEND text "${target}: ${closure}\n")
  endforeach()
  file(WRITE ${PROJECT_BINARY_DIR}/layers.txt "${text}")
endfunction()

# fruitcover_add_test(<name> SOURCES ... DEPS ...): a GoogleTest binary registered with CTest.
function(fruitcover_add_test name)
  if(NOT FRUITCOVER_BUILD_TESTS)
    return()
  endif()
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} GTest::gtest GTest::gtest_main fruitcover_options fruitcover_testsupport)
  target_compile_definitions(${name} PRIVATE
    FRUITCOVER_SHARED_DIR="${FRUITCOVER_SHARED_DIR}"
    FRUITCOVER_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    FRUITCOVER_BINARY_DIR="${PROJECT_BINARY_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

add_library(fruitcover_testsupport INTERFACE)
target_include_directories(fruitcover_testsupport INTERFACE ${PROJECT_SOURCE_DIR}/testsupport/include)
