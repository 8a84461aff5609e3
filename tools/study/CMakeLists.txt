# roadwork-study (`roadwork study`): the accuracy study over speeds, LiDAR noise and detectors.
configure_file(roadwork_study.py ${PROJECT_BINARY_DIR}/bin/roadwork-study COPYONLY)
install(PROGRAMS roadwork_study.py DESTINATION ${CMAKE_INSTALL_BINDIR} RENAME roadwork-study)
