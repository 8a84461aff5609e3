# The SDK: headers plus a CMake package. Plugins include nothing else.
add_library(roadwork_sdk INTERFACE)
add_library(RoadworkSDK::sdk ALIAS roadwork_sdk)
target_include_directories(roadwork_sdk INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(roadwork_sdk INTERFACE Eigen3::Eigen)
target_compile_features(roadwork_sdk INTERFACE cxx_std_17)

# roadwork/geo.h: local frame <-> WGS84 <-> UTM
add_library(roadwork_sdk_geo INTERFACE)
add_library(RoadworkSDK::geo ALIAS roadwork_sdk_geo)
target_link_libraries(roadwork_sdk_geo INTERFACE roadwork_sdk ${GeographicLib_LIBRARIES})
target_include_directories(roadwork_sdk_geo INTERFACE ${GeographicLib_INCLUDE_DIRS})

# roadwork/opencv.h: Image <-> cv::Mat
add_library(roadwork_sdk_opencv INTERFACE)
add_library(RoadworkSDK::opencv ALIAS roadwork_sdk_opencv)
target_link_libraries(roadwork_sdk_opencv INTERFACE roadwork_sdk opencv_core)

set_target_properties(roadwork_sdk PROPERTIES EXPORT_NAME sdk)
set_target_properties(roadwork_sdk_geo PROPERTIES EXPORT_NAME geo)
set_target_properties(roadwork_sdk_opencv PROPERTIES EXPORT_NAME opencv)

include(${CMAKE_CURRENT_SOURCE_DIR}/cmake/RoadworkPlugin.cmake)

install(DIRECTORY include/roadwork DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS roadwork_sdk roadwork_sdk_geo roadwork_sdk_opencv EXPORT RoadworkSDKTargets)

include(CMakePackageConfigHelpers)
set(ROADWORK_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/RoadworkSDK)
configure_package_config_file(cmake/RoadworkSDKConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/RoadworkSDKConfig.cmake
  INSTALL_DESTINATION ${ROADWORK_CMAKE_DIR}
  PATH_VARS ROADWORK_PLUGIN_INSTALL_DIR)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/RoadworkSDKConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES
  ${CMAKE_CURRENT_BINARY_DIR}/RoadworkSDKConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/RoadworkSDKConfigVersion.cmake
  cmake/RoadworkPlugin.cmake
  DESTINATION ${ROADWORK_CMAKE_DIR})
install(EXPORT RoadworkSDKTargets NAMESPACE RoadworkSDK:: DESTINATION ${ROADWORK_CMAKE_DIR})
