# Tests by area: tests/<area>/CMakeLists.txt, each test labelled with its area
# (core, sim, pipeline, detector, eval, dds, ibeo, lidar, map, fuzz).
include(GoogleTest)

# roadwork_add_test(<name> LABEL <area> SOURCES <src>... [LIBRARIES <lib>...] [TIMEOUT <s>]
#                   [PROPERTIES <ctest property> <value>...])
# One GoogleTest executable; its tests are registered one by one with CTest, run from the
# source tree root so that graph and scenario paths read as in the docs. PROPERTIES go to every
# test of it (fixtures, environment).
function(roadwork_add_test name)
  cmake_parse_arguments(ARG "" "LABEL;TIMEOUT" "SOURCES;LIBRARIES;PROPERTIES" ${ARGN})
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 300)
  endif()
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE GTest::gtest GTest::gtest_main roadwork_testing ${ARG_LIBRARIES})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
  target_compile_definitions(${name} PRIVATE
    ROADWORK_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    ROADWORK_BINARY_DIR="${PROJECT_BINARY_DIR}")
  gtest_discover_tests(${name}
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
    PROPERTIES LABELS ${ARG_LABEL} TIMEOUT ${ARG_TIMEOUT} ${ARG_PROPERTIES}
    DISCOVERY_TIMEOUT 60)
endfunction()

# clang++ that links -fsanitize=fuzzer (Debian: clang and libclang-rt-<version>-dev), for the
# libFuzzer targets of tests/ibeo and tests/map; empty without one (only their corpus smoke tests
# run then).
set(ROADWORK_LIBFUZZER_CLANGXX "")
find_program(_fuzz_clangxx NAMES clang++ clang++-19 clang++-18 clang++-17 clang++-16 clang++-15 clang++-14)
if(_fuzz_clangxx)
  set(_probe ${CMAKE_CURRENT_BINARY_DIR}/libfuzzer_probe.cpp)
  file(WRITE ${_probe}
       "#include <cstddef>\n#include <cstdint>\n"
       "extern \"C\" int LLVMFuzzerTestOneInput(const std::uint8_t*, std::size_t) { return 0; }\n")
  execute_process(
    COMMAND ${_fuzz_clangxx} -fsanitize=fuzzer,address,undefined ${_probe} -o ${CMAKE_CURRENT_BINARY_DIR}/libfuzzer_probe
    RESULT_VARIABLE _probe_result OUTPUT_QUIET ERROR_QUIET)
  if(_probe_result EQUAL 0)
    set(ROADWORK_LIBFUZZER_CLANGXX ${_fuzz_clangxx})
  endif()
endif()

file(GLOB _test_lists RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/*/CMakeLists.txt)
list(SORT _test_lists)
foreach(_list ${_test_lists})
  get_filename_component(_dir ${_list} DIRECTORY)
  add_subdirectory(${_dir})
endforeach()
