# Shared compile settings and helpers for the per-stage library targets.

add_library(fruitcover_options INTERFACE)
target_compile_options(fruitcover_options INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor
                                                    -Wold-style-cast -Wcast-align -Woverloaded-virtual
                                                    # GCC 12 false positive on std::string concatenation at -O3
                                                    # (GCC bug 105329); the warning is reliable on newer compilers.
                                                    -Wno-restrict)
if(FRUITCOVER_WERROR)
  target_compile_options(fruitcover_options INTERFACE -Werror)
endif()
if(FRUITCOVER_SANITIZE)
  # GCC's -Wmaybe-uninitialized gives false positives inside libstdc++ under the sanitizers'
  # instrumentation (GCC documents this); the release build keeps the warning.
  target_compile_options(fruitcover_options INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer
                                                      -fno-sanitize-recover=undefined -Wno-maybe-uninitialized)
  target_link_options(fruitcover_options INTERFACE -fsanitize=address,undefined)
endif()

# fruitcover_add_library(<stage> SOURCES ... DEPS ...): library target fruitcover_<stage>
# with public headers under <stage>/include/fruitcover/<stage>/.
function(fruitcover_add_library stage)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(fruitcover_${stage} ${ARG_SOURCES})
  add_library(fruitcover::${stage} ALIAS fruitcover_${stage})
  target_include_directories(fruitcover_${stage} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(fruitcover_${stage} PUBLIC ${ARG_DEPS} PRIVATE fruitcover_options ${ARG_PRIVATE_DEPS})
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
