# roadwork-ibeo (`roadwork ibeo info FILE`, `roadwork ibeo dump FILE --json`): what an IDC
# recording holds.
add_executable(roadwork-ibeo main.cpp)
target_link_libraries(roadwork-ibeo PRIVATE roadwork_ibeo_convert nlohmann_json::nlohmann_json)
install(TARGETS roadwork-ibeo RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
