roadwork_add_test(eval_tests LABEL eval
  SOURCES eval_metrics_test.cpp eval_cli_test.cpp eval_files.cpp
  LIBRARIES roadwork_eval roadwork_geojson_writer)
target_include_directories(eval_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
# The CLI tests run the real executable.
add_dependencies(eval_tests roadwork-eval)
