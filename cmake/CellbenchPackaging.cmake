# Install rules not tied to one target, and the Debian package (cpack -G DEB from the build dir).
# The package installs under /usr with configuration in /etc (systemd/install_layout.cmake).
install(FILES README.md DESTINATION share/doc/cellbench)
install(DIRECTORY docs/ DESTINATION share/doc/cellbench FILES_MATCHING PATTERN "*.md")

set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME cellbench)
set(CPACK_PACKAGE_VENDOR "cellbench")
set(CPACK_PACKAGE_CONTACT "cellbench maintainers <cellbench@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "${PROJECT_DESCRIPTION}")
set(CPACK_PACKAGE_DESCRIPTION
    "cellbenchd measures industrial robots in a test cell: ISO 9283 characteristics, base and tool "
    "calibration with a tracker, KUKA RSI/EKI, NDI trackers, Modbus interlocks. Includes the "
    "cellbench CLI, the cellbench-sim simulators, the systemd unit and the KRC controller files.")
set(CPACK_PACKAGE_VERSION "${PROJECT_VERSION}")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
# DESTDIR staging with CMAKE_INSTALL_PREFIX=/usr, so install_layout.cmake puts /etc at the root.
set(CPACK_SET_DESTDIR ON)
set(CPACK_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION misc)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
# Shared libraries from dpkg-shlibdeps where it exists, plus what the maintainer scripts and the
# unit need; the libraries are also named so the package is right without dpkg-dev.
find_program(CELLBENCH_DPKG_SHLIBDEPS dpkg-shlibdeps)
if(CELLBENCH_DPKG_SHLIBDEPS)
  set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
  set(CPACK_DEBIAN_PACKAGE_DEPENDS "systemd (>= 247)")
else()
  set(CPACK_DEBIAN_PACKAGE_DEPENDS
      "systemd (>= 247), libmodbus5 (>= 3.1), libsystemd0, libsqlite3-0 (>= 3.22), libpugixml1v5, "
      "libfmt9, libspdlog1.10-fmt9 | libspdlog1.10, libstdc++6 (>= 11), libc6 (>= 2.35)")
  string(REPLACE ";" "" CPACK_DEBIAN_PACKAGE_DEPENDS "${CPACK_DEBIAN_PACKAGE_DEPENDS}")
endif()
set(CPACK_STRIP_FILES ON)
set(CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA
    "${PROJECT_SOURCE_DIR}/packaging/postinst;${PROJECT_SOURCE_DIR}/packaging/prerm;${PROJECT_SOURCE_DIR}/packaging/postrm;${PROJECT_SOURCE_DIR}/packaging/conffiles")
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)
include(CPack)
