# The runtime: graph files, plugin loader, schedulers (libroadwork_core), the `roadwork` CLI,
# and the test harness behind roadwork/testing.h (libroadwork_testing).
add_library(roadwork_core SHARED
  src/diagnostics.cpp
  src/registry.cpp
  src/graph_file.cpp
  src/option_values.cpp
  src/graph_builder.cpp
  src/runtime.cpp
  src/scheduler_deterministic.cpp
  src/scheduler_realtime.cpp
  src/stats.cpp
  src/run_graph.cpp
  src/search_path.cpp
  src/text.cpp)
target_include_directories(roadwork_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(roadwork_core PUBLIC roadwork_sdk PRIVATE yaml-cpp nlohmann_json::nlohmann_json Threads::Threads ${CMAKE_DL_LIBS})
target_compile_definitions(roadwork_core PRIVATE ROADWORK_PLUGIN_SUBDIR="roadwork/plugins"
  ROADWORK_SOURCE_GRAPHS_DIR="${PROJECT_SOURCE_DIR}/graphs")

add_library(roadwork_testing SHARED src/testing.cpp)
target_link_libraries(roadwork_testing PUBLIC roadwork_sdk roadwork_core)
add_library(RoadworkSDK::testing ALIAS roadwork_testing)
set_target_properties(roadwork_core PROPERTIES EXPORT_NAME core)
set_target_properties(roadwork_testing PROPERTIES EXPORT_NAME testing)

add_executable(roadwork
  cli/main.cpp
  cli/cmd_run.cpp
  cli/cmd_validate.cpp
  cli/cmd_plugins.cpp
  cli/cmd_graph.cpp
  cli/external.cpp)
target_link_libraries(roadwork PRIVATE roadwork_core)

install(TARGETS roadwork RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS roadwork_core roadwork_testing EXPORT RoadworkRuntimeTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/roadwork_core DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT RoadworkRuntimeTargets NAMESPACE RoadworkSDK:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/RoadworkSDK)
