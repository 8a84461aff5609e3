# The map service (label map): model and merge, the two stores, the fleet drives, the WZDx feed,
# the diff and the web map, and the fuzzing of the drive-file reader (label fuzz). Each part's tests
# are in their own file below.
include(${CMAKE_CURRENT_SOURCE_DIR}/merge.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/postgis.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/feed.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/diff.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/fuzz.cmake)
