# @brief CPack: the Debian package evfuse_<version>_<arch>.deb (`cpack -G DEB` in the build folder),
# the layout of install.cmake for the prefix /usr. Runtime dependencies come from dpkg-shlibdeps
# (Fast DDS, OpenCV, yaml-cpp, spdlog, Aravis, libsystemd, ...); the maintainer scripts in
# deploy/packaging/debian create the user evfuse from the installed sysusers.d file and reload
# systemd only where it runs. Every file under /etc/evfuse is a conffile.

set(EVFUSE_PACKAGE_MAINTAINER "evfuse maintainers <evfuse@localhost>" CACHE STRING
    "Maintainer field of the Debian package")

set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME evfuse)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "${PROJECT_DESCRIPTION}")
set(CPACK_PACKAGE_CONTACT "${EVFUSE_PACKAGE_MAINTAINER}")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
# cpack installs with DESTDIR=<staging> and the prefix /usr, the layout of a plain
# `cmake --install --prefix /usr`: install_runtime.cmake's absolute destinations (/etc/evfuse,
# /lib/systemd/system) land in the staging folder. (Without DESTDIR cpack would install to
# <staging>/usr, read as the prefix, and /etc/evfuse would become /usr/etc/evfuse.)
set(CPACK_SET_DESTDIR ON)
set(CPACK_INSTALL_PREFIX ${CPACK_PACKAGING_INSTALL_PREFIX})
# The evfuse CLI compiles in the configure-time folders of its defaults (tools/CMakeLists.txt:
# EVFUSE_INSTALLED_CONFIG_DIR, ...): a package for users is built from a tree configured with
# -DCMAKE_INSTALL_PREFIX=/usr, or its CLI looks for <prefix>/etc/evfuse.
if(NOT CMAKE_INSTALL_PREFIX STREQUAL CPACK_PACKAGING_INSTALL_PREFIX)
  message(STATUS "evfuse: CMAKE_INSTALL_PREFIX is ${CMAKE_INSTALL_PREFIX}: the evfuse CLI of a "
                 "package built here looks for its configs in ${CMAKE_INSTALL_FULL_SYSCONFDIR}/evfuse "
                 "(configure with -DCMAKE_INSTALL_PREFIX=/usr for a release package)")
endif()
set(CPACK_STRIP_FILES ON)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION misc)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
# postinst runs systemd-sysusers (Debian 12: in systemd, or systemd-standalone-sysusers).
set(CPACK_DEBIAN_PACKAGE_DEPENDS "systemd | systemd-standalone-sysusers | adduser")

# conffiles: the configs and DDS profiles, at their place for the package's prefix.
evfuse_install_layout(${CPACK_PACKAGING_INSTALL_PREFIX})
set(_evfuse_conffiles "")
foreach(file IN LISTS EVFUSE_CONFIG_FILES)
  get_filename_component(name ${file} NAME)
  string(APPEND _evfuse_conffiles "${EVFUSE_L_CONFDIR}/config/${name}\n")
endforeach()
foreach(file IN LISTS EVFUSE_DDS_FILES)
  get_filename_component(name ${file} NAME)
  string(APPEND _evfuse_conffiles "${EVFUSE_L_CONFDIR}/dds/${name}\n")
endforeach()
file(CONFIGURE OUTPUT ${PROJECT_BINARY_DIR}/packaging/debian/conffiles CONTENT "${_evfuse_conffiles}")
set(CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA
    ${CMAKE_CURRENT_LIST_DIR}/debian/postinst ${CMAKE_CURRENT_LIST_DIR}/debian/prerm
    ${CMAKE_CURRENT_LIST_DIR}/debian/postrm ${PROJECT_BINARY_DIR}/packaging/debian/conffiles)
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION TRUE)

include(CPack)
