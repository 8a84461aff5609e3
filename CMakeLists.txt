cmake_minimum_required(VERSION 3.22)
project(roadwork VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(ROADWORK_BUILD_TESTS "Build the test suite" ON)
option(ROADWORK_BUILD_BENCHMARKS "Build the benchmarks" ON)
option(ROADWORK_WITH_TORCH "Build the LibTorch detector backend if LibTorch is found" ON)

include(GNUInstallDirs)

# One layout for the build and the install tree: bin/roadwork, lib/libroadwork_core.so,
# lib/roadwork/plugins/*.so. The runtime finds its plugins relative to its own library.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)
set(ROADWORK_PLUGIN_OUTPUT_DIR ${PROJECT_BINARY_DIR}/lib/roadwork/plugins)
set(ROADWORK_PLUGIN_INSTALL_DIR ${CMAKE_INSTALL_LIBDIR}/roadwork/plugins)
set(CMAKE_INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")

list(APPEND CMAKE_MODULE_PATH /usr/share/cmake/geographiclib)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs videoio dnn)
find_package(yaml-cpp REQUIRED)
find_package(GeographicLib REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)

add_compile_options(-Wall -Wextra -Wno-unused-parameter)
find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

add_subdirectory(sdk)
add_subdirectory(core)
add_subdirectory(map)  # before plugins: output.map links its library
add_subdirectory(plugins)
add_subdirectory(tools)

if(ROADWORK_BUILD_TESTS)
  find_package(GTest REQUIRED)
  enable_testing()
  add_subdirectory(tests)
endif()
if(ROADWORK_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()

install(DIRECTORY graphs/ DESTINATION ${CMAKE_INSTALL_DATADIR}/roadwork/graphs)
install(DIRECTORY scenarios/ DESTINATION ${CMAKE_INSTALL_DATADIR}/roadwork/scenarios OPTIONAL)
install(DIRECTORY models/ DESTINATION ${CMAKE_INSTALL_DATADIR}/roadwork/models OPTIONAL)
