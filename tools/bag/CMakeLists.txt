# roadwork-bag (`roadwork bag info BAG`): what a rosbag2 bag holds, as `ros2 bag info` prints it.
if(NOT TARGET roadwork_rosbag2)
  return()
endif()
add_executable(roadwork-bag main.cpp)
target_link_libraries(roadwork-bag PRIVATE roadwork_rosbag2)
install(TARGETS roadwork-bag RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
