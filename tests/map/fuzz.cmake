# The reader of vehicles' files under fuzzing (label fuzz): the seed corpus once through the
# target built with the project's compiler, and, where clang++ links libFuzzer, 15 s of
# libFuzzer on a fresh copy of the corpus (tests/ibeo/fuzz_fresh_corpus.cmake).
set(_map_fuzz_dir ${CMAKE_CURRENT_SOURCE_DIR})
add_executable(map_drive_file_fuzz_smoke ${_map_fuzz_dir}/drive_file_fuzz.cpp)
target_compile_definitions(map_drive_file_fuzz_smoke PRIVATE MAP_FUZZ_STANDALONE_MAIN)
target_link_libraries(map_drive_file_fuzz_smoke PRIVATE roadwork_map)
set_target_properties(map_drive_file_fuzz_smoke PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
add_test(NAME map_drive_file_fuzz_corpus_smoke COMMAND map_drive_file_fuzz_smoke ${_map_fuzz_dir}/fuzz_corpus)
set_tests_properties(map_drive_file_fuzz_corpus_smoke PROPERTIES LABELS fuzz TIMEOUT 60)

if(ROADWORK_LIBFUZZER_CLANGXX)
  set(_map_src ${PROJECT_SOURCE_DIR}/map/src)
  set(_fuzz_sources ${_map_fuzz_dir}/drive_file_fuzz.cpp ${_map_src}/drive_files.cpp ${_map_src}/model.cpp)
  set(_fuzz_binary ${PROJECT_BINARY_DIR}/tests/map_drive_file_fuzz)
  get_target_property(_eigen_includes Eigen3::Eigen INTERFACE_INCLUDE_DIRECTORIES)
  add_custom_command(
    OUTPUT ${_fuzz_binary}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${PROJECT_BINARY_DIR}/tests
    COMMAND ${ROADWORK_LIBFUZZER_CLANGXX} -std=c++17 -O1 -g -fsanitize=fuzzer,address,undefined
            -fno-sanitize-recover=undefined -I${PROJECT_SOURCE_DIR}/map/include -I${PROJECT_SOURCE_DIR}/sdk/include
            -I${_eigen_includes} ${_fuzz_sources} -lGeographicLib -o ${_fuzz_binary}
    DEPENDS ${_fuzz_sources} ${PROJECT_SOURCE_DIR}/map/include/roadwork_map/drive_files.h
            ${PROJECT_SOURCE_DIR}/map/include/roadwork_map/model.h ${PROJECT_SOURCE_DIR}/sdk/include/roadwork/utc.h
    COMMENT "Building the map's drive-file libFuzzer target with ${ROADWORK_LIBFUZZER_CLANGXX}"
    VERBATIM)
  add_custom_target(map_drive_file_fuzz ALL DEPENDS ${_fuzz_binary})

  set(_fuzz_work ${PROJECT_BINARY_DIR}/tests/map_fuzz_work)
  add_test(NAME map_drive_file_fuzz_corpus_copy
           COMMAND ${CMAKE_COMMAND} -DFROM=${_map_fuzz_dir}/fuzz_corpus -DTO=${_fuzz_work}
                   -P ${PROJECT_SOURCE_DIR}/tests/ibeo/fuzz_fresh_corpus.cmake)
  set_tests_properties(map_drive_file_fuzz_corpus_copy PROPERTIES LABELS fuzz FIXTURES_SETUP map_fuzz_corpus)
  add_test(NAME map_drive_file_fuzz_libfuzzer
           COMMAND ${_fuzz_binary} -max_total_time=15 -rss_limit_mb=2048 -timeout=10 -print_final_stats=1
                   -artifact_prefix=${_fuzz_work}/crash- ${_fuzz_work}/corpus
           WORKING_DIRECTORY ${_fuzz_work})
  set_tests_properties(map_drive_file_fuzz_libfuzzer PROPERTIES LABELS fuzz TIMEOUT 120
                       FIXTURES_REQUIRED map_fuzz_corpus)
endif()
