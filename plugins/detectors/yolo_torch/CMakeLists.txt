# detector.yolo_torch needs Debian's libtorch-dev; without it the plugin is skipped.
if(NOT ROADWORK_WITH_TORCH)
  message(STATUS "detector.yolo_torch: disabled (ROADWORK_WITH_TORCH=OFF)")
  return()
endif()
find_package(Torch QUIET PATHS /usr/lib/x86_64-linux-gnu/cmake/Torch)
if(NOT Torch_FOUND)
  message(STATUS "detector.yolo_torch: LibTorch not found, plugin skipped (apt install libtorch-dev)")
  return()
endif()
# Torch's imported targets are directory-scoped; the tests, the benchmark and the evaluation tool
# link the backend from other folders, so make them visible project-wide.
get_property(_torch_targets DIRECTORY PROPERTY IMPORTED_TARGETS)
foreach(_t ${_torch_targets})
  set_target_properties(${_t} PROPERTIES IMPORTED_GLOBAL TRUE)
endforeach()
# The backend as a static library so the tests, the benchmark and the evaluation tool use it too.
add_library(roadwork_yolo_torch_backend STATIC torch_backend.cpp)
target_include_directories(roadwork_yolo_torch_backend PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(roadwork_yolo_torch_backend PUBLIC roadwork_yolo_common ${TORCH_LIBRARIES})
set_target_properties(roadwork_yolo_torch_backend PROPERTIES POSITION_INDEPENDENT_CODE ON)
roadwork_add_plugin(roadwork_detector_yolo_torch SOURCES yolo_torch_plugin.cpp LIBRARIES roadwork_yolo_torch_backend)
