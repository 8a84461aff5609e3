# The simulator: scenario model, world building, renderer, LUX-ECU model and ground truth as a
# static library (used by the plugin, the roadwork-sim tool, tests and benchmarks).
add_library(roadwork_simcore STATIC
  src/diagnostics.cpp
  src/path.cpp
  src/scenario_parser.cpp
  src/object_models.cpp
  src/world_builder.cpp
  src/trajectory.cpp
  src/renderer.cpp
  src/truth.cpp
  src/topdown.cpp
  src/dataset.cpp
  src/lux_ecu.cpp
  src/spinning_lidar.cpp
  src/nodes.cpp)
target_include_directories(roadwork_simcore PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(roadwork_simcore PUBLIC
  RoadworkSDK::sdk RoadworkSDK::geo RoadworkSDK::opencv
  opencv_core opencv_imgproc opencv_imgcodecs
  yaml-cpp nlohmann_json::nlohmann_json)
set_target_properties(roadwork_simcore PROPERTIES CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)

roadwork_add_plugin(roadwork_sim SOURCES nodes/plugin_entry.cpp LIBRARIES roadwork_simcore)

# `roadwork sim ...` dispatches to this executable in the bin folder.
add_executable(roadwork-sim tool/roadwork_sim_main.cpp)
target_link_libraries(roadwork-sim PRIVATE roadwork_simcore)
target_compile_definitions(roadwork-sim PRIVATE ROADWORK_SIM_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/scenarios")
install(TARGETS roadwork-sim RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
