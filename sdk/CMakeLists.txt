# The SDK: headers plus a CMake package. Plugins include nothing else.
add_library(roadwork_sdk INTERFACE)
add_library(RoadworkSDK::sdk ALIAS roadwork_sdk)
target_include_directories(roadwork_sdk INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(roadwork_sdk INTERFACE Eigen3::Eigen)
target_compile_features(roadwork_sdk INTERFACE cxx_std_17)

# Components, each with its own export set so that an installed SDK asks only for the
# dependencies of the components a plugin names (RoadworkSDKConfig.cmake.in).

# roadwork/geo.h: local frame <-> WGS84 <-> UTM. GeographicLib's library is added by the
# package config where it is found, so no path of this machine is exported.
add_library(roadwork_sdk_geo INTERFACE)
add_library(RoadworkSDK::geo ALIAS roadwork_sdk_geo)
target_link_libraries(roadwork_sdk_geo INTERFACE roadwork_sdk $<BUILD_INTERFACE:${GeographicLib_LIBRARIES}>)
target_include_directories(roadwork_sdk_geo INTERFACE $<BUILD_INTERFACE:${GeographicLib_INCLUDE_DIRS}>)

# roadwork/opencv.h: Image <-> cv::Mat
add_library(roadwork_sdk_opencv INTERFACE)
add_library(RoadworkSDK::opencv ALIAS roadwork_sdk_opencv)
target_link_libraries(roadwork_sdk_opencv INTERFACE roadwork_sdk opencv_core)

# roadwork/json.h: the messages as nlohmann::json
add_library(roadwork_sdk_json INTERFACE)
add_library(RoadworkSDK::json ALIAS roadwork_sdk_json)
target_link_libraries(roadwork_sdk_json INTERFACE roadwork_sdk nlohmann_json::nlohmann_json)

set_target_properties(roadwork_sdk PROPERTIES EXPORT_NAME sdk)
set_target_properties(roadwork_sdk_geo PROPERTIES EXPORT_NAME geo)
set_target_properties(roadwork_sdk_opencv PROPERTIES EXPORT_NAME opencv)
set_target_properties(roadwork_sdk_json PROPERTIES EXPORT_NAME json)

include(${CMAKE_CURRENT_SOURCE_DIR}/cmake/RoadworkPlugin.cmake)

install(DIRECTORY include/roadwork DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS roadwork_sdk EXPORT RoadworkSDKTargets)
install(TARGETS roadwork_sdk_geo EXPORT RoadworkSDKGeoTargets)
install(TARGETS roadwork_sdk_opencv EXPORT RoadworkSDKOpenCVTargets)
install(TARGETS roadwork_sdk_json EXPORT RoadworkSDKJsonTargets)

include(CMakePackageConfigHelpers)
set(ROADWORK_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/RoadworkSDK)
configure_package_config_file(cmake/RoadworkSDKConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/RoadworkSDKConfig.cmake
  INSTALL_DESTINATION ${ROADWORK_CMAKE_DIR}
  PATH_VARS ROADWORK_PLUGIN_INSTALL_DIR CMAKE_INSTALL_DATADIR)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/RoadworkSDKConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES
  ${CMAKE_CURRENT_BINARY_DIR}/RoadworkSDKConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/RoadworkSDKConfigVersion.cmake
  cmake/RoadworkPlugin.cmake
  DESTINATION ${ROADWORK_CMAKE_DIR})
foreach(_set RoadworkSDKTargets RoadworkSDKGeoTargets RoadworkSDKOpenCVTargets RoadworkSDKJsonTargets)
  install(EXPORT ${_set} NAMESPACE RoadworkSDK:: DESTINATION ${ROADWORK_CMAKE_DIR})
endforeach()
