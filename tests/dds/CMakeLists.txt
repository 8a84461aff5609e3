# DDS transport tests (label dds): loopback only, each test process on its own domain id.
if(NOT TARGET roadwork_dds)
  return()
endif()
roadwork_add_test(dds_transport_test LABEL dds
  SOURCES ros2_convert_test.cpp odometry_topics_test.cpp
  LIBRARIES roadwork_dds opencv_imgcodecs)

roadwork_add_test(dds_split_graph_test LABEL dds TIMEOUT 300
  SOURCES split_graph_test.cpp
  LIBRARIES nlohmann_json::nlohmann_json)

if(TARGET roadwork_rosbag2)
  roadwork_add_test(dds_bag_test LABEL dds
    SOURCES bag_test.cpp
    LIBRARIES roadwork_rosbag2 sqlite3)
endif()
