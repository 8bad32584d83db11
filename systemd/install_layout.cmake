# Runs at install time (install(CODE) in systemd/CMakeLists.txt): installs the files whose place or
# content depends on the install prefix. /usr (the Debian package) puts configuration in /etc;
# any other prefix (a test's temporary one, /usr/local) in <prefix>/etc.
set(_prefix "${CMAKE_INSTALL_PREFIX}")
if(_prefix STREQUAL "/usr")
  set(_etc "/etc")
else()
  set(_etc "${_prefix}/etc")
endif()
set(CELLBENCH_BINDIR "${_prefix}/bin")
set(CELLBENCH_SYSCONFDIR "${_etc}")
set(CELLBENCH_DOCDIR "${_prefix}/share/doc/cellbench")
# One generated unit per destination: installs into different prefixes may run concurrently.
string(MD5 _tag "$ENV{DESTDIR}|${_prefix}")
set(_unit "${CELLBENCH_SYSTEMD_BINARY_DIR}/${_tag}/cellbenchd.service")
configure_file("${CELLBENCH_SYSTEMD_SOURCE_DIR}/cellbenchd.service.in" "${_unit}" @ONLY)
file(INSTALL DESTINATION "${_prefix}/lib/systemd/system" TYPE FILE FILES "${_unit}")
file(INSTALL DESTINATION "${_prefix}/lib/sysusers.d" TYPE FILE
     FILES "${CELLBENCH_SYSTEMD_SOURCE_DIR}/cellbench.sysusers.conf" RENAME cellbench.conf)
file(INSTALL DESTINATION "${_prefix}/lib/tmpfiles.d" TYPE FILE
     FILES "${CELLBENCH_SYSTEMD_SOURCE_DIR}/cellbench.tmpfiles.conf" RENAME cellbench.conf)
file(INSTALL DESTINATION "${_etc}/cellbench" TYPE FILE
     FILES "${CELLBENCH_CONFIG_SOURCE_DIR}/cell.example.json" "${CELLBENCH_CONFIG_SOURCE_DIR}/sim.json")
