# Runtime tests (label core).

# Deliberately broken or conflicting plugin libraries, each in its own folder so they never
# land on the default plugin path.
function(core_test_plugin name dir)
  add_library(${name} MODULE ${ARGN})
  target_link_libraries(${name} PRIVATE roadwork_sdk)
  set_target_properties(${name} PROPERTIES PREFIX "lib" CXX_VISIBILITY_PRESET hidden
    LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests/plugins/${dir})
endfunction()
core_test_plugin(rwtest_wrong_abi wrong_abi plugins/wrong_abi.cpp)
core_test_plugin(rwtest_newer_api newer_api plugins/newer_api.cpp)
core_test_plugin(rwtest_no_entry no_entry plugins/no_entry.cpp)
core_test_plugin(rwtest_dup_a duplicate plugins/duplicate_a.cpp)
core_test_plugin(rwtest_dup_b duplicate plugins/duplicate_b.cpp)
core_test_plugin(rwtest_bad_contract bad_contract plugins/bad_contract.cpp)
# A library that cannot be loaded: it needs a symbol nobody provides.
core_test_plugin(rwtest_unresolved unresolved plugins/unresolved.cpp)
target_link_options(rwtest_unresolved PRIVATE -Wl,--unresolved-symbols=ignore-all)
set(_test_plugins rwtest_wrong_abi rwtest_newer_api rwtest_no_entry rwtest_dup_a rwtest_dup_b rwtest_bad_contract rwtest_unresolved)

roadwork_add_test(core_tests LABEL core
  SOURCES test_graph_file.cpp test_validation.cpp test_scheduler.cpp test_registry.cpp test_harness.cpp
          test_geometry.cpp test_cli.cpp test_parse.cpp test_sdk_output.cpp
  LIBRARIES roadwork_core roadwork_sdk_geo roadwork_sdk_json)
target_include_directories(core_tests PRIVATE ${PROJECT_SOURCE_DIR}/plugins/examples/basic)
add_dependencies(core_tests ${_test_plugins} roadwork roadwork_examples)

# The SDK as a third party sees it: install into a temporary prefix, build the out-of-tree
# example plugin against it, run it with the installed `roadwork`.
add_test(NAME core_installed_sdk_out_of_tree_plugin
  COMMAND ${CMAKE_COMMAND} -E env bash ${CMAKE_CURRENT_SOURCE_DIR}/installed_sdk_test.sh
          ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR} ${CMAKE_COMMAND})
set_tests_properties(core_installed_sdk_out_of_tree_plugin PROPERTIES LABELS core TIMEOUT 600)
