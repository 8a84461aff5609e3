# Benchmarks: build/bin/bench_<name>. Figures are medians over repetitions; see docs/benchmarks.md.
# roadwork_add_benchmark(<name> SOURCES <src>... [LIBRARIES <lib>...])
function(roadwork_add_benchmark name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBRARIES" ${ARGN})
  add_executable(bench_${name} ${ARG_SOURCES})
  target_link_libraries(bench_${name} PRIVATE benchmark::benchmark ${ARG_LIBRARIES})
  # Shared fixtures of tests and benchmarks (e.g. the hand-computable level camera).
  target_include_directories(bench_${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
  target_compile_definitions(bench_${name} PRIVATE
    ROADWORK_SOURCE_DIR="${PROJECT_SOURCE_DIR}" ROADWORK_BINARY_DIR="${PROJECT_BINARY_DIR}")
endfunction()

file(GLOB _bench_lists RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/*/CMakeLists.txt)
list(SORT _bench_lists)
foreach(_list ${_bench_lists})
  get_filename_component(_dir ${_list} DIRECTORY)
  add_subdirectory(${_dir})
endforeach()
