# Ibeo protocol, conversion, node, TCP, CLI and graph tests (label ibeo) and the parser's fuzz runs
# (label fuzz).
roadwork_add_test(ibeo_protocol_test LABEL ibeo
  SOURCES ibeo_protocol_test.cpp
  LIBRARIES roadwork_ibeo_protocol)

roadwork_add_test(ibeo_convert_test LABEL ibeo
  SOURCES ibeo_convert_test.cpp
  LIBRARIES roadwork_ibeo_convert)

# The node tests load the plugin from the build's plugin folder and run bin/roadwork ibeo ...;
# the graph test also needs the simulator, detector, fusion and output plugins (built with `all`).
roadwork_add_test(ibeo_nodes_test LABEL ibeo
  SOURCES ibeo_nodes_test.cpp
  LIBRARIES roadwork_ibeo_convert nlohmann_json::nlohmann_json)
roadwork_add_test(ibeo_tcp_test LABEL ibeo
  SOURCES ibeo_tcp_test.cpp
  LIBRARIES roadwork_ibeo_convert)
roadwork_add_test(ibeo_graph_test LABEL ibeo
  SOURCES ibeo_graph_test.cpp
  LIBRARIES roadwork_ibeo_convert)
foreach(_test ibeo_nodes_test ibeo_tcp_test ibeo_graph_test)
  add_dependencies(${_test} roadwork_ibeo roadwork-ibeo)
endforeach()

# The fuzz target built with the project's compiler and a main that runs the seed corpus once.
add_executable(ibeo_fuzz_smoke ibeo_fuzz.cpp)
target_compile_definitions(ibeo_fuzz_smoke PRIVATE IBEO_FUZZ_STANDALONE_MAIN)
target_link_libraries(ibeo_fuzz_smoke PRIVATE roadwork_ibeo_protocol)
set_target_properties(ibeo_fuzz_smoke PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
add_test(NAME ibeo_fuzz_corpus_smoke COMMAND ibeo_fuzz_smoke ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_corpus)
set_tests_properties(ibeo_fuzz_corpus_smoke PROPERTIES LABELS fuzz TIMEOUT 60)

# The real libFuzzer binary, when clang++ can link -fsanitize=fuzzer (ROADWORK_LIBFUZZER_CLANGXX,
# probed in tests/CMakeLists.txt). Built by clang++ directly from the protocol sources, apart from
# the project's compiler and flags; run for 15 s on a copy of the corpus, which libFuzzer grows.
set(IBEO_FUZZ_CLANGXX ${ROADWORK_LIBFUZZER_CLANGXX})
if(ROADWORK_LIBFUZZER_CLANGXX)
  set(IBEO_FUZZ_AVAILABLE ON)
else()
  set(IBEO_FUZZ_AVAILABLE OFF)
endif()
if(IBEO_FUZZ_AVAILABLE)
  message(STATUS "ibeo: libFuzzer target with ${IBEO_FUZZ_CLANGXX}")
  set(_protocol_dir ${PROJECT_SOURCE_DIR}/plugins/sensors/ibeo)
  set(_fuzz_sources ${CMAKE_CURRENT_SOURCE_DIR}/ibeo_fuzz.cpp ${_protocol_dir}/ibeo_header.cpp
      ${_protocol_dir}/ibeo_objects.cpp ${_protocol_dir}/ibeo_scan.cpp ${_protocol_dir}/ibeo_writer.cpp)
  set(_fuzz_binary ${PROJECT_BINARY_DIR}/tests/ibeo_fuzz)
  add_custom_command(
    OUTPUT ${_fuzz_binary}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${PROJECT_BINARY_DIR}/tests
    COMMAND ${IBEO_FUZZ_CLANGXX} -std=c++17 -O1 -g -fsanitize=fuzzer,address,undefined
            -fno-sanitize-recover=undefined -I${_protocol_dir} ${_fuzz_sources} -o ${_fuzz_binary}
    DEPENDS ${_fuzz_sources} ${_protocol_dir}/ibeo_protocol.h
    COMMENT "Building the Ibeo libFuzzer target with ${IBEO_FUZZ_CLANGXX}"
    VERBATIM)
  add_custom_target(ibeo_fuzz ALL DEPENDS ${_fuzz_binary})

  set(_fuzz_work ${PROJECT_BINARY_DIR}/tests/ibeo_fuzz_work)
  add_test(NAME ibeo_fuzz_corpus_copy
           COMMAND ${CMAKE_COMMAND} -DFROM=${CMAKE_CURRENT_SOURCE_DIR}/fuzz_corpus -DTO=${_fuzz_work}
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_fresh_corpus.cmake)
  set_tests_properties(ibeo_fuzz_corpus_copy PROPERTIES LABELS fuzz FIXTURES_SETUP ibeo_fuzz_corpus)
  add_test(NAME ibeo_fuzz_libfuzzer
           COMMAND ${_fuzz_binary} -max_total_time=15 -rss_limit_mb=2048 -timeout=10 -print_final_stats=1
                   -artifact_prefix=${_fuzz_work}/crash- ${_fuzz_work}/corpus
           WORKING_DIRECTORY ${_fuzz_work})
  set_tests_properties(ibeo_fuzz_libfuzzer PROPERTIES LABELS fuzz TIMEOUT 120 FIXTURES_REQUIRED ibeo_fuzz_corpus)
else()
  message(STATUS "ibeo: no clang++ with libFuzzer (-fsanitize=fuzzer): only the corpus smoke test")
endif()
