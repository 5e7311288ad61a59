# CPack: a Debian package (skeltrack_<version>_amd64.deb) with both binaries,
# the resources, a .desktop entry and the icon.
include(GNUInstallDirs)
install(DIRECTORY ${CMAKE_SOURCE_DIR}/resources/ DESTINATION ${CMAKE_INSTALL_DATADIR}/skeltrack)
install(FILES skeltrack-studio.desktop DESTINATION ${CMAKE_INSTALL_DATADIR}/applications)
install(FILES ${CMAKE_SOURCE_DIR}/resources/icons/skeltrack.svg
        DESTINATION ${CMAKE_INSTALL_DATADIR}/icons/hicolor/scalable/apps)

set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME skeltrack)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_VENDOR "skeltrack developers")
set(CPACK_PACKAGE_CONTACT "skeltrack developers <skeltrack@users.noreply.invalid>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "Skeleton-based optical motion capture: labelling, tracking, calibration")
set(CPACK_RESOURCE_FILE_LICENSE ${CMAKE_SOURCE_DIR}/LICENSE)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_ARCHITECTURE amd64)
# Library dependencies are read off the binaries by dpkg-shlibdeps.
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
include(CPack)

if(SKELTRACK_TESTS)
  add_test(NAME package_installs_and_runs
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/package_test.sh ${CMAKE_BINARY_DIR})
  set_tests_properties(package_installs_and_runs PROPERTIES LABELS "packaging;slow"
                       TIMEOUT 600 RUN_SERIAL TRUE)
endif()
